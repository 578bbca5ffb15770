"""`roslaunch davinci server.launch store:=hdfs backend:=hadoop` against `davinci hadoop start`.

No hdfs_uri or hadoop_state_dir argument: the server, the collector and the gateway find the
NameNode in the cluster's own state directory (``$DAVINCI_HADOOP_STATE``, as `davinci hadoop`
uses), and a build_map job runs on YARN with its progress and application in job_status.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from testpaths import INTEL_LOG

from davinci.hadoop.cluster import ClusterConfig
from davinci.io import open_scan_stream
from davinci.io.bag import write_bag
from davinci.ros.launch import ServerLaunch
from davinci.store import open_store

ROBOT = "launchbot"


def test_server_launch_with_hdfs_store_and_hadoop_backend_needs_no_uri(
    hadoop_cluster: ClusterConfig, ros_test_node: str, tmp_path: Path, monkeypatch
) -> None:
    import rospy

    from davinci.srv import BuildMap, GetJobStatus

    bag = tmp_path / "launchbot-0.bag"
    write_bag(bag, open_scan_stream(INTEL_LOG)[:40], robot=ROBOT)
    store = open_store("hdfs", uri=hadoop_cluster.namenode_uri)  # the launch's default root
    store.put(ROBOT, bag, uploader="test")
    monkeypatch.setenv("DAVINCI_HADOOP_STATE", str(hadoop_cluster.state_dir))
    # roslaunch's nodes get the plain environment of a new shell: no HADOOP_CONF_DIR.
    monkeypatch.delenv("HADOOP_CONF_DIR", raising=False)
    args = {
        "store": "hdfs", "backend": "hadoop", "robots": ROBOT, "state_dir": tmp_path / "state",
        "particles": 4, "tasks": 2, "resolution": 0.1,
    }  # fmt: skip
    server = ServerLaunch(args, tmp_path / "launch.log", timeout=240)
    try:
        reply = rospy.ServiceProxy("/davinci/build_map", BuildMap)(
            robots=[ROBOT], map_name="launched", seed=1
        )
        assert reply.success, reply.message
        status_of = rospy.ServiceProxy("/davinci/job_status", GetJobStatus)
        messages = []
        deadline = time.monotonic() + 600
        while True:
            status = status_of(job_id=reply.job_id).status
            messages.append((status.progress, status.message))
            if status.state_name in ("succeeded", "failed"):
                break
            assert time.monotonic() < deadline, messages[-1]
            time.sleep(0.5)
        assert status.state_name == "succeeded", status.message
        assert any("YARN application_" in m and "/proxy/application_" in m for _, m in messages)
    finally:
        server.stop()
    assert os.environ["DAVINCI_HADOOP_STATE"] == str(hadoop_cluster.state_dir)
    assert "maps/launched/1/map.yaml" in store.list_keys("maps/launched")
    assert "hdfs://127.0.0.1:9000" not in (tmp_path / "launch.log").read_text()
