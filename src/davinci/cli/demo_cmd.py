"""``davinci demo``: the whole pipeline on the embedded default, on one machine.

roslaunch starts the DAvinCi server (its own ROS master on a free port, the local store, the local
backend); a simulated robot drives through the office world and its data is published on
``/robot1/...``; the data collector records it and pushes the bag to the store; a ``build_map``
job runs FastSLAM; the map is served. The demo prints where the map image is and the commands to
look at the map and the job, and scores the map's trajectory against the simulator's ground truth.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import time
from pathlib import Path

from tqdm import tqdm

from davinci.cli.simulate_cmd import output_paths, write_simulation
from davinci.eval import ate_rmse
from davinci.io.trajectory import read_trajectory
from davinci.sim import simulate
from davinci.slam.config import SlamConfig

ROBOT = "robot1"
MAP = "building"


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "demo",
        help="run the whole pipeline on one machine (make demo)",
        description="Start the server, drive a simulated robot, collect its bag, build and serve "
        "the map.",
    )
    parser.add_argument("-o", "--output", default="out/demo", help="demo directory")
    parser.add_argument("--world", default="office", help="simulated world")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--particles", type=int, default=30)
    parser.add_argument("--resolution", type=float, default=SlamConfig.resolution, help="m/cell")
    parser.add_argument(
        "--serve",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="keep the server running until Ctrl-C (default: when run from a terminal)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from davinci.ros.launch import free_port

    out = Path(args.output).resolve()
    state = out / "state"
    out.mkdir(parents=True, exist_ok=True)
    # The demo's own master, so it never disturbs a roscore already running on this machine.
    os.environ["ROS_MASTER_URI"] = master = f"http://127.0.0.1:{free_port()}/"
    os.environ.setdefault("ROS_IP", "127.0.0.1")
    os.environ.setdefault("ROS_LOG_DIR", str(out / "ros-logs"))

    print(f"1/5 simulating the {args.world} world (seed {args.seed})")
    simulation = simulate(args.world, args.seed, robot=ROBOT, progress=True)
    kind, truth_path, png_path = output_paths(out / f"{ROBOT}.bag")
    write_simulation(simulation, out / f"{ROBOT}.bag", kind, truth_path, png_path)

    print(f"2/5 starting the DAvinCi server (master {master}, state in {state})")
    server, page = start_server(args, state, out / "server.log")
    print(f"    web page (while the demo runs): {page}")
    try:
        return drive_and_build(args, out, page, master, truth_path)
    finally:
        server.stop()


def start_server(args: argparse.Namespace, state: Path, log: Path):
    """roslaunch the server with its HTTP gateway; returns the launch and the page's URL."""
    import rospy

    from davinci.gateway.tokens import add_token
    from davinci.ros.launch import ServerLaunch, free_port

    token = add_token(state / "tokens.yaml", "demo")
    port = free_port()
    launch_args = {
        "state_dir": state, "robots": ROBOT, "default_map": MAP, "particles": args.particles,
        "resolution": args.resolution, "idle_close": 300, "split_duration": 600,
        "tokens_file": state / "tokens.yaml", "http_port": port,
    }  # fmt: skip
    server = ServerLaunch(launch_args, log)
    rospy.init_node("davinci_demo", disable_signals=True)
    return server, f"http://127.0.0.1:{port}/?token={token}"


def drive_and_build(args, out: Path, page: str, master: str, truth_path: Path) -> int:
    from std_srvs.srv import Trigger

    from davinci.ros.playback import collector_subscribers, play_when_recorded
    from davinci.srv import BuildMap

    print(f"3/5 the robot drives: its data goes out on /{ROBOT}/scan, /{ROBOT}/odom, /tf")
    with tqdm(desc="robot1 publishing", unit="msg") as bar:

        def advance(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        play_when_recorded(out / f"{ROBOT}.bag", collector_subscribers(ROBOT), progress=advance)
    closed = call("/data_collector/close_bags", Trigger)
    print(f"    data collector: {closed.message}")

    print(f"4/5 build_map: FastSLAM with {args.particles} particles on the local backend")
    reply = call("/davinci/build_map", BuildMap, robots=[ROBOT], map_name=MAP, seed=args.seed)
    if not reply.success:
        print(f"davinci demo: build_map refused: {reply.message}", file=sys.stderr)
        return 1
    status = follow_job(reply.job_id)
    if status.state_name != "succeeded":
        print(f"davinci demo: job {reply.job_id} failed: {status.message}", file=sys.stderr)
        return 1

    version_dir = out / "state" / "maps" / MAP / str(status.map_version)
    score = ate_rmse(read_trajectory(version_dir / "trajectory.txt"), read_trajectory(truth_path))
    serve = sys.stdin.isatty() if args.serve is None else args.serve
    print("5/5 the map is served" if serve else "5/5 the map was built and served")
    print(f"    map image:       {version_dir / 'map.png'}")
    print(f"    map_server files: {version_dir / 'map.yaml'}")
    print(
        f"    trajectory:      {version_dir / 'trajectory.txt'} "
        f"(ATE RMSE {score.rmse:.3f} m against the simulator's ground truth)"
    )
    print(f"    simulated run:   {out / (ROBOT + '.png')}")
    if not serve:
        # The server stops with the demo: its web page and services would be dead links.
        print("  the server has stopped; `davinci demo --serve` keeps it running (Ctrl-C stops")
        print("  it) and prints its web page and the commands to look at the job and the map")
        return 0
    print(f"    web page:        {page}")
    print("  look at it (in another shell, after `source env.sh`):")
    print(f"    export ROS_MASTER_URI={master}")
    print(f'    rosservice call /davinci/job_status "{{job_id: {reply.job_id}}}"')
    print('    rosservice call /davinci/list_maps "{}"')
    print(
        f'    rosservice call /davinci/get_map_section "{{map_name: {MAP}, x: 0, y: 0, '
        'width: 5, height: 5}"'
    )
    print("    rostopic echo -n1 /davinci/map_metadata")
    print("the server keeps running; Ctrl-C stops it")
    signal.signal(signal.SIGTERM, signal.default_int_handler)  # `kill` stops it cleanly too
    signal.signal(signal.SIGINT, signal.default_int_handler)  # even if started with it ignored
    with contextlib.suppress(KeyboardInterrupt):
        signal.pause()
    return 0


def call(name: str, service_type, **fields):
    import rospy

    return rospy.ServiceProxy(name, service_type)(**fields)


def follow_job(job_id: str):
    """Poll the job's status with a progress bar until it ends; return the last status."""
    from davinci.srv import GetJobStatus

    with tqdm(total=100, desc=f"job {job_id}", unit="%") as bar:
        while True:
            status = call("/davinci/job_status", GetJobStatus, job_id=job_id).status
            bar.update(round(100 * status.progress) - bar.n)
            bar.set_postfix_str(status.message[:40])
            if status.state_name in ("succeeded", "failed"):
                return status
            time.sleep(0.5)
