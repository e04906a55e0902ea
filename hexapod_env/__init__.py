"""hexapod_env: MuJoCo/Gymnasium testbed for the hybrid position/force leg controller."""
