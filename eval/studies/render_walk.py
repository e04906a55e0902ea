"""Pictures of Hexapod-v0 walking (issue 9, item 7): a rendered frame (PNG) and a short video
(MP4) of a controller walking, headless, from a camera that follows the body.

    MUJOCO_GL=egl hexapod-render-walk --terrain rough --out docs/results/hexapod

writes ``<out>/walk_<terrain>.png`` (the frame at ``--frame-time``, by default the middle of
the walk) and ``<out>/walk_<terrain>.mp4`` (``--fps`` frames per simulated second, real time).
The policy is the built-in controller by default (``builtin``: ``gains`` mode, zero action, of
``--variant``); ``--policy`` takes what :mod:`hexapod_env.eval.evaluate` takes (a baseline,
``tuned:<file>`` or a trained model). Cameras (``hexapod_env/assets/hexapod/scene.xml``):
``perspective`` (default, from the front right, above) and ``side``, both tracking the robot's
centre of mass, as does the scene's sun (an oblique directional light, so the body and legs cast
shadows on the ground). On uneven terrain the floor plane's mirror reflection is turned off for the
pictures (the plane lies under the terrain, and its reflection would show the legs through it).

The MP4 needs ``imageio`` with its ffmpeg plugin (``imageio-ffmpeg``, which the ``video`` extra
brings in through ``moviepy``); without them, ``--no-video`` writes the PNG alone.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

import gymnasium as gym
import numpy as np

import hexapod_env  # noqa: F401  (registers the envs)
from hexapod_env.cli import (
    check_output_folder,
    check_seed,
    parse_env_kwarg,
    require_extra,
)
from hexapod_env.registration import CURRENT_VERSION

__all__ = ["CAMERAS", "main", "render_walk"]

ENV_ID = CURRENT_VERSION["hexapod"]  # the current Hexapod
CAMERAS = ("perspective", "side")
TERRAINS = ("flat", "rough", "step")


def _video_writer(path: Path, fps: int):
    try:
        import imageio.v2 as imageio

        writer = imageio.get_writer(
            path, fps=fps, codec="libx264", quality=7, macro_block_size=16, pixelformat="yuv420p"
        )
    except (ImportError, ValueError, RuntimeError) as exc:
        raise RuntimeError(
            f"writing the MP4 needs imageio with imageio-ffmpeg (pip install "
            f"'hexapod_env[video]'), or pass --no-video: {exc}"
        ) from exc
    return writer


def _hide_floor_reflection(model) -> None:
    floor = model.geom("floor").id
    material = model.geom_matid[floor]
    if material >= 0:
        model.mat_reflectance[material] = 0.0


def render_walk(
    out: Path,
    terrain: str = "rough",
    policy: str = "builtin",
    variant: str = "paper",
    seed: int = 0,
    seconds: float = 6.0,
    fps: int = 25,
    width: int = 1024,
    height: int = 576,
    camera: str = "perspective",
    frame_time: float | None = None,
    video: bool = True,
    name: str | None = None,
    env_kwargs: dict | None = None,
) -> dict:
    """Walk one seeded episode of Hexapod-v0 and write a PNG frame and an MP4 of it.

    Args:
        out: folder for the files (made if missing).
        terrain: ``"flat"``, ``"rough"`` or ``"step"`` (the env's ``terrain``).
        policy: a policy spec of :mod:`hexapod_env.eval.evaluate` (default: the built-in
            controller).
        variant: the built-in controller's variant, ``"paper"`` or ``"improved"``.
        seed: the episode's reset seed (terrain, start noise).
        seconds: seconds of walking after the stand (the env's ``walk_time``), in (0, 60].
        fps: video frames per simulated second; a divisor of the agent's 50 Hz (1, 2, 5, 10,
            25, 50).
        width, height: frame size in pixels, multiples of 16 (the MP4's macro blocks), at
            most 1920 x 1088.
        camera: ``"perspective"`` or ``"side"`` (both follow the body).
        frame_time: simulated time of the PNG frame, s (default: the middle of the walk); the
            episode's last frame if it ends earlier.
        video: write the MP4 too.
        name: file stem (default ``walk_<terrain>``).
        env_kwargs: further Hexapod-v0 kwargs (``payload_kg``, ``forward_speed``, ...).

    Returns a dict: ``png`` and ``mp4`` (paths, ``mp4`` None without video), ``frames``,
    ``frame_time`` (the PNG's), ``steps``, ``distance_m`` (torso x walked), ``fell``.
    """
    from matplotlib.image import imsave

    from hexapod_env.eval.policy_specs import load_policy, policy_env_kwargs, policy_mode

    if terrain not in TERRAINS:
        raise ValueError(f"terrain must be one of {TERRAINS}, got {terrain!r}")
    if camera not in CAMERAS:
        raise ValueError(f"camera must be one of {CAMERAS}, got {camera!r}")
    for label, size, top in (("width", width, 1920), ("height", height, 1088)):
        if not (isinstance(size, int) and 16 <= size <= top and size % 16 == 0):
            raise ValueError(f"{label} must be a multiple of 16 in [16, {top}], got {size!r}")
    if not (math.isfinite(seconds) and 0 < seconds <= 60):
        raise ValueError(f"seconds must be in (0, 60], got {seconds!r}")
    if isinstance(fps, bool) or not isinstance(fps, int) or fps < 1:
        raise ValueError(
            f"fps must be an integer >= 1 dividing the agent's steps per second, got {fps!r}"
        )
    kwargs = {"terrain": terrain, "variant": variant, "walk_time": float(seconds)}
    kwargs |= dict(env_kwargs or {})
    explicit = kwargs.pop("control_mode", None)
    kwargs = policy_env_kwargs(policy, ENV_ID, kwargs, policy_mode(policy, explicit))
    env = gym.make(
        ENV_ID, render_mode="rgb_array", width=width, height=height, camera_name=camera, **kwargs
    )
    try:
        u = env.unwrapped
        steps_per_s = 1.0 / u.dt
        every = steps_per_s / fps
        if not (isinstance(fps, int) and fps >= 1 and abs(every - round(every)) < 1e-9):
            raise ValueError(
                f"fps must divide the agent's {steps_per_s:g} steps per second, got {fps!r}"
            )
        every = round(every)
        pol = load_policy(policy, env)
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        stem = name or f"walk_{terrain}"
        png, mp4 = out / f"{stem}.png", (out / f"{stem}.mp4" if video else None)
        if frame_time is None:
            frame_time = u.walk.stand_time + 0.5 * seconds
        frame_step = max(0, round(frame_time / u.dt))
        writer = _video_writer(mp4, fps) if video else None
        obs, info = env.reset(seed=seed)
        if terrain != "flat":
            _hide_floor_reflection(u.model)
        x0 = float(info["body_position"][0])
        frames, step, saved, fell = 0, 0, None, False
        start = np.array([True])
        try:
            while True:
                if step % every == 0 or step == frame_step:
                    frame = env.render()
                    if step % every == 0 and writer is not None:
                        writer.append_data(frame)
                        frames += 1
                    if step == frame_step:
                        imsave(png, frame)
                        saved = step * u.dt
                action, _ = pol.predict(obs, episode_start=start, deterministic=True)
                start = np.array([False])
                obs, _, terminated, truncated, info = env.step(action)
                step += 1
                fell = fell or bool(info.get("fell", False))
                if terminated or truncated:
                    break
            frame = env.render()
            if saved is None:  # the episode ended before frame_time: its last frame
                imsave(png, frame)
                saved = step * u.dt
        finally:
            if writer is not None:
                writer.close()
        return {
            "png": png,
            "mp4": mp4,
            "frames": frames,
            "frame_time": saved,
            "steps": step,
            "distance_m": float(info["body_position"][0]) - x0,
            "fell": fell,
        }
    finally:
        env.close()


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("docs/results/hexapod"), help="folder")
    parser.add_argument("--terrain", default="rough", choices=TERRAINS)
    parser.add_argument(
        "--policy", default="builtin", help="policy spec, as hexapod_env.eval.evaluate"
    )
    parser.add_argument("--variant", default="paper", choices=("paper", "improved"))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--seconds", type=float, default=6.0, help="walk time after the stand")
    parser.add_argument("--fps", type=int, default=25)
    parser.add_argument("--width", type=int, default=1024)
    parser.add_argument("--height", type=int, default=576)
    parser.add_argument("--camera", default="perspective", choices=CAMERAS)
    parser.add_argument("--frame-time", type=float, help="s of the PNG (default: mid-walk)")
    parser.add_argument("--name", help="file stem (default walk_<terrain>)")
    parser.add_argument("--no-video", action="store_true", help="write the PNG only")
    parser.add_argument(
        "--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help="any env kwarg"
    )
    args = parser.parse_args(argv)
    if not args.no_video:
        require_extra(parser, "video", ("imageio", "imageio_ffmpeg"))
    env_kwargs = dict(parse_env_kwarg(item, parser) for item in args.env_kwarg)
    check_seed(parser, "--seed", args.seed)
    if args.fps < 1:
        parser.error(
            f"--fps must be >= 1 (a divisor of the agent's 50 steps per second), got {args.fps}"
        )
    check_output_folder(parser, "--out", args.out)  # before the walk is rendered
    if "MUJOCO_GL" not in os.environ:
        print("note: MUJOCO_GL is not set; headless, run with MUJOCO_GL=egl")
    try:
        result = render_walk(
            args.out,
            terrain=args.terrain,
            policy=args.policy,
            variant=args.variant,
            seed=args.seed,
            seconds=args.seconds,
            fps=args.fps,
            width=args.width,
            height=args.height,
            camera=args.camera,
            frame_time=args.frame_time,
            video=not args.no_video,
            name=args.name,
            env_kwargs=env_kwargs,
        )
    except ValueError as exc:
        parser.error(str(exc))
    print(
        f"{result['png']} (t = {result['frame_time']:.2f} s)"
        + (
            f", {result['mp4']} ({result['frames']} frames at {args.fps} fps)"
            if result["mp4"]
            else ""
        )
        + f"; walked {result['distance_m']:.3f} m in {result['steps']} steps"
        + (", fell" if result["fell"] else "")
    )
    return result


if __name__ == "__main__":
    main()
