"""Studies, benchmarks and reports: the commands built on top of the library.

The law study, the paper reproduction, the benchmarks, the walking pictures, the physics report
and Extenics from data. They may import the evaluation library (``eval``), the training layer
(``train``) and the package; nothing in the library or in ``train`` imports them
(``docs/architecture.md``).
"""
