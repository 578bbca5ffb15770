"""The HTTP gateway under load on loopback: map fetches by 50 clients and concurrent bag uploads.

The whole server runs as users start it (``roslaunch davinci server.launch`` with its own ROS
master). A 1000 x 900 cell (900,000) map of the simulator's office floor is put in the server's
map registry before it starts; 50 clients, each with a token of its own, then fetch it as JSON,
ROS binary and PNG. Five clients upload 20 MB bags (the Intel log, lap after lap) at once;
every stored bag is read back from the store and its SHA-256 compared with the file sent.
"""

from __future__ import annotations

import asyncio
import dataclasses
import json
import math
import os
import signal
import socket
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from tornado.httpclient import AsyncHTTPClient, HTTPRequest
from tqdm import tqdm

from davinci.gateway.tokens import add_token
from davinci.io import open_scan_stream
from davinci.io.bag import write_bag
from davinci.maps import OccupancyMap, write_map_server
from davinci.server.maps import MapRegistry
from davinci.sim.floor_map import floor_map
from davinci.sim.worlds import WORLDS
from davinci.store import open_store
from davinci.store.bag_info import sha256_of
from davinci.team.se2 import compose, relative

DATASETS = Path(__file__).resolve().parents[4] / "shared" / "datasets" / "intel"
INTEL_LOG = DATASETS / "intel-raw.clf"
CLIENTS = 50
REQUESTS_PER_CLIENT = 8
MAP_SHAPE = (900, 1000)  # rows, columns: 900,000 cells
UPLOADS = 5
UPLOAD_BYTES = 20 * 10**6
FORMS = {
    "JSON (rosbridge)": ("", {}),
    "ROS binary": ("", {"Accept": "application/x-ros-binary"}),
    "PNG": (".png", {}),
}


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def office_map() -> OccupancyMap:
    """The office world rasterised at 0.05 m: walls occupied, the floor free, outside unknown."""
    walls = WORLDS["office"]().walls
    xmin, ymin = walls[:, [0, 2]].min(), walls[:, [1, 3]].min()
    return floor_map(walls, (xmin - 2.0, ymin - 2.0), MAP_SHAPE, 0.05, seen=8.0)


def seed_map(state_dir: Path) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        write_map_server(tmp, office_map())
        MapRegistry(state_dir / "maps").publish("bench", Path(tmp), "bench-seed", ["robot1"])


def write_upload_bags(directory: Path) -> list[Path]:
    """Five different bags of about 20 MB each: the Intel log driven again and again (each lap
    shifted in time after the last, its odometry going on from where the last lap's ended, so
    that the server's checks find no jump), each bag starting on a different day."""
    intel = open_scan_stream(INTEL_LOG)
    probe = directory / "probe.bag"
    write_bag(probe, intel, robot="bench1")
    laps = math.ceil(UPLOAD_BYTES / probe.stat().st_size)
    probe.unlink()
    lap_seconds = intel.scans[-1].stamp - intel.scans[0].stamp + 1.0
    odometry = np.array([scan.odom_pose for scan in intel.scans])
    lap_motion = relative(odometry[0], odometry)  # each pose from the lap's first
    starts = [odometry[0]]
    for _ in range(laps - 1):
        starts.append(compose(starts[-1], lap_motion[-1]))
    paths = []
    for number in range(UPLOADS):
        scans = [
            scan._replace(
                stamp=scan.stamp + number * 86400.0 + lap * lap_seconds,
                odom_pose=compose(start, motion),
            )
            for lap, start in enumerate(starts)
            for scan, motion in zip(intel.scans, lap_motion, strict=True)
        ]
        path = directory / f"upload-{number}.bag"
        write_bag(path, dataclasses.replace(intel, scans=scans), robot=f"bench{number + 1}")
        paths.append(path)
    return paths


def write_tokens(path: Path) -> dict[str, str]:
    """A token per client: viewers for every robot, each uploader for its own robot."""
    viewers = {f"viewer{i}": add_token(path, f"viewer{i}") for i in range(CLIENTS)}
    uploaders = {
        f"bench{i + 1}": add_token(path, f"bench{i + 1}", [f"bench{i + 1}"]) for i in range(UPLOADS)
    }
    return viewers | uploaders


def start_server(state_dir: Path, tokens_file: Path, http_port: int, log: Path) -> subprocess.Popen:
    master_port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{master_port}/", ROS_IP="127.0.0.1")
    env["ROS_LOG_DIR"] = str(state_dir / "roslog")
    command = ["roslaunch", "-p", str(master_port), "davinci", "server.launch"]
    command += [f"state_dir:={state_dir}", f"http_port:={http_port}", f"tokens_file:={tokens_file}"]
    return subprocess.Popen(
        command, env=env, stdout=log.open("w"), stderr=subprocess.STDOUT, start_new_session=True
    )


async def wait_until_served(client: AsyncHTTPClient, url: str, token: str) -> None:
    deadline = time.monotonic() + 120
    while True:
        try:
            answer = await client.fetch(
                f"{url}/api/v1/maps?name=bench",
                headers={"Authorization": f"Bearer {token}"},
                raise_error=False,
            )
            if answer.code == 200:
                return
        except OSError:  # not listening yet
            pass
        if time.monotonic() > deadline:
            raise RuntimeError("the gateway did not serve the map list within 120 s")
        await asyncio.sleep(0.5)


async def fetch_load(client: AsyncHTTPClient, url: str, tokens: dict[str, str], form: str) -> dict:
    suffix, headers = FORMS[form]
    latencies: list[float] = []
    sizes: set[int] = set()
    failures = 0
    bar = tqdm(total=CLIENTS * REQUESTS_PER_CLIENT, desc=f"map as {form}", unit="req")

    async def one_client(number: int) -> None:
        nonlocal failures
        auth = {"Authorization": f"Bearer {tokens[f'viewer{number}']}", **headers}
        for _ in range(REQUESTS_PER_CLIENT):
            began = time.perf_counter()
            answer = await client.fetch(
                f"{url}/api/v1/maps/bench{suffix}", headers=auth, raise_error=False
            )
            latencies.append(time.perf_counter() - began)
            failures += answer.code != 200
            sizes.add(len(answer.body))
            bar.update()

    began = time.perf_counter()
    await asyncio.gather(*(one_client(number) for number in range(CLIENTS)))
    wall = time.perf_counter() - began
    bar.close()
    return {
        "form": form,
        "requests": len(latencies),
        "failures": failures,
        "bytes": max(sizes),
        "rps": len(latencies) / wall,
        "p50": float(np.percentile(latencies, 50)),
        "p99": float(np.percentile(latencies, 99)),
    }


async def upload_load(
    client: AsyncHTTPClient, url: str, tokens: dict[str, str], bags: list[Path]
) -> tuple[list[dict], float]:
    async def upload(number: int, path: Path) -> dict:
        robot = f"bench{number + 1}"

        async def stream_body(write) -> None:
            with path.open("rb") as source:
                while chunk := source.read(256 * 1024):
                    await write(chunk)

        began = time.perf_counter()
        answer = await client.fetch(
            HTTPRequest(
                f"{url}/api/v1/bags?robot={robot}",
                method="POST",
                headers={
                    "Authorization": f"Bearer {tokens[robot]}",
                    "Content-Length": str(path.stat().st_size),
                },
                body_producer=stream_body,
                request_timeout=900,
            ),
            raise_error=False,
        )
        return {
            "path": path,
            "size": path.stat().st_size,
            "status": answer.code,
            "seconds": time.perf_counter() - began,
            "answer": answer.body,
        }

    began = time.perf_counter()
    results = await asyncio.gather(*(upload(n, path) for n, path in enumerate(bags)))
    return list(results), time.perf_counter() - began


def check_stored(state_dir: Path, results: list[dict], scratch: Path) -> list[str]:
    """For each upload: whether the store holds a bag whose content hashes like the file sent."""
    store = open_store("local", root=state_dir / "store")
    verdicts = []
    for result in results:
        if result["status"] != 201:
            verdicts.append(f"HTTP {result['status']}: {result['answer'][:200]!r}")
            continue
        bag_id = json.loads(result["answer"])["bag"]["bag_id"]
        copy = store.fetch(bag_id, scratch / f"{bag_id}.bag")
        same = sha256_of(copy) == sha256_of(result["path"])
        verdicts.append("sha256 match" if same else "SHA-256 MISMATCH")
    return verdicts


def run() -> str:
    with tempfile.TemporaryDirectory(prefix="davinci-bench-http-") as tmp:
        tmp_path = Path(tmp)
        state_dir = tmp_path / "state"
        print("preparing a 900,000-cell map and five 20 MB bags ...", flush=True)
        seed_map(state_dir)
        bags = write_upload_bags(tmp_path)
        tokens = write_tokens(tmp_path / "tokens.yaml")
        port = free_port()
        launch = start_server(state_dir, tmp_path / "tokens.yaml", port, tmp_path / "launch.log")
        url = f"http://127.0.0.1:{port}"
        try:
            fetches, uploads, upload_wall = asyncio.run(measure(url, tokens, bags))
            verdicts = check_stored(state_dir, uploads, tmp_path)
        finally:
            os.killpg(launch.pid, signal.SIGINT)
            launch.wait(timeout=60)
    return report(fetches, uploads, upload_wall, verdicts)


async def measure(url: str, tokens: dict[str, str], bags: list[Path]):
    AsyncHTTPClient.configure(None, max_clients=CLIENTS + UPLOADS, max_body_size=64 * 2**20)
    client = AsyncHTTPClient()
    await wait_until_served(client, url, tokens["viewer0"])
    fetches = [await fetch_load(client, url, tokens, form) for form in FORMS]
    uploads, upload_wall = await upload_load(client, url, tokens, bags)
    return fetches, uploads, upload_wall


def report(
    fetches: list[dict], uploads: list[dict], upload_wall: float, verdicts: list[str]
) -> str:
    lines = [
        "## HTTP gateway under load (loopback)",
        "",
        f"{CLIENTS} concurrent clients, {REQUESTS_PER_CLIENT} requests each, fetching a "
        f"{MAP_SHAPE[1]} x {MAP_SHAPE[0]} = {MAP_SHAPE[0] * MAP_SHAPE[1]:,}-cell map "
        "(`GET /api/v1/maps/bench[.png]`); clients and server share the machine.",
        "",
        "| form | requests | failures | body | requests/s | p50 | p99 |",
        "|---|---|---|---|---|---|---|",
    ]
    for f in fetches:
        lines.append(
            f"| {f['form']} | {f['requests']} | {f['failures']} | {f['bytes'] / 1e6:.2f} MB | "
            f"{f['rps']:.1f} | {f['p50'] * 1000:.0f} ms | {f['p99'] * 1000:.0f} ms |"
        )
    total_mb = sum(result["size"] for result in uploads) / 1e6
    lines += [
        "",
        f"{len(uploads)} concurrent bag uploads (`POST /api/v1/bags`, streamed), "
        f"{total_mb:.1f} MB in {upload_wall:.1f} s ({total_mb / upload_wall:.1f} MB/s including "
        "validation of every bag before it is stored):",
        "",
        "| bag | size | status | seconds | stored intact |",
        "|---|---|---|---|---|",
    ]
    for result, verdict in zip(uploads, verdicts, strict=True):
        lines.append(
            f"| {result['path'].name} | {result['size'] / 1e6:.1f} MB | "
            f"{result['status']} | {result['seconds']:.1f} | {verdict} |"
        )
    text = "\n".join(lines)
    print(text)
    return text
