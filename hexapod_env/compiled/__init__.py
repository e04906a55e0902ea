"""The compiled layer: the numba code of the 1 kHz loop, one file per job.

Each function is a scalar, allocation-free twin of a readable numpy oracle elsewhere in the
package, and tested against it (module: job; oracle):

* ``leg_model``: FK, Jacobian, the model torque ``H qr'' + C qr' + G``, the analytic IK;
  :mod:`hexapod_env.kinematics`, :mod:`hexapod_env.dynamics`.
* ``controller_tick``: one tick of the hybrid controller (beliefs, fusion, decision, the two
  laws); :mod:`hexapod_env.controllers` (the paper's equations).
* ``body_layer``: the hexapod's posture loop and each tick's reference row;
  :mod:`hexapod_env.posture`, :mod:`hexapod_env.body_frames`.
* ``world_loop``: the whole 1 kHz loop around MuJoCo's ``mj_step``; its Python run is the
  simulation's ``"python"`` backend (:class:`hexapod_env.simulation.LegSimulation`).
* ``observation``: the envs' per-leg observation (:data:`hexapod_env.layout.OBSERVATION`).
* ``contact_term``: the reward's contact term over one agent step;
  :meth:`hexapod_env.envs.tasks.TrackingTask.contact_term`.
* ``episode_loop``: a whole fixed-controller episode, step after step of ``world_loop``'s
  loop, recording what the envs' Python reads (:mod:`hexapod_env.fixed_episode` replays it
  through the env's code; its oracle is stepping the env, bitwise).
* ``walk_plan``: the episode's body plan (gait, load weights, load sharing);
  :mod:`hexapod_env.gait_generator`, :mod:`hexapod_env.load_sharing`.
* ``cache_guard``: the layer's ``jit`` decorator, and the guard that drops a numba cache built
  for other sources or layouts.

Arrays are flat float64 with columns named in :mod:`hexapod_env.layout`. Nothing here imports
from the layers above (controllers, simulation, envs).
"""
