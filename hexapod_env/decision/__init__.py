"""The two-stage decision: Extenics offline, neutrosophic/DSmT online."""
