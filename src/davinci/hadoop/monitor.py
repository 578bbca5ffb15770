"""Watch a submitted MapReduce job while it runs: its YARN application and its map tasks' counters.

The job client (``pydoop submit``) logs ``Submitted application application_<ts>_<n>``; from
then on its ApplicationMaster, through the ResourceManager's web proxy (the tracking URL), gives
the job's counters, which include the running map tasks' own counters as they report them
(every few seconds). FastSLAM's
map tasks count the scans they have filtered in ``DAvinCi/SCANS_FILTERED``: that is the job's
real progress, where YARN's own map progress stays at 0 % until a task's one input line is done.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from davinci.hadoop.cluster import ClusterConfig
from davinci.hadoop.status import get_json

APPLICATION = re.compile(r"Submitted application (application_\d+_\d+)")
COUNTER_GROUP = "DAvinCi"
SCANS_COUNTER = "SCANS_FILTERED"


@dataclass(frozen=True)
class Application:
    """A submitted YARN application: its id and the URL of its web page."""

    application_id: str
    tracking_url: str


def submitted_application(client_log: Path) -> str | None:
    """The application id the job client logged, once it has submitted the job."""
    try:
        match = APPLICATION.search(client_log.read_text(errors="replace"))
    except OSError:
        return None
    return match.group(1) if match else None


def tracking_url(cluster: ClusterConfig, application_id: str) -> str:
    """The application's tracking URL: the ResourceManager's web proxy (embedded in the RM, as
    ``yarn.web-proxy.address`` is unset), which shows the ApplicationMaster's job page while it
    runs and the RM's application page after."""
    return cluster.http_url("RM_HTTP_PORT", f"/proxy/{application_id}/")


def job_counter(cluster: ClusterConfig, application_id: str, group: str, name: str) -> int | None:
    """A running job's counter summed over its tasks so far (None while the ApplicationMaster
    does not answer: starting, or already gone)."""
    proxy = f"/proxy/{application_id}/ws/v1/mapreduce/jobs"
    jobs = get_json(cluster.http_url("RM_HTTP_PORT", proxy))
    job_list = ((jobs or {}).get("jobs") or {}).get("job") or []
    if not job_list:
        return None
    counters = get_json(cluster.http_url("RM_HTTP_PORT", f"{proxy}/{job_list[0]['id']}/counters"))
    groups: list[dict[str, Any]] = ((counters or {}).get("jobCounters") or {}).get(
        "counterGroup"
    ) or []
    for counter_group in groups:
        if counter_group.get("counterGroupName") == group:
            for counter in counter_group.get("counter") or []:
                if counter.get("name") == name:
                    return int(counter.get("totalCounterValue", 0))
    return 0


class JobMonitor:
    """Polled while the job client runs: reports the application once, and scans as they grow.

    ``on_submitted(application)`` is called once the job is on YARN; ``on_scans(count)`` with
    the scans filtered since the last call, never more than ``expected_scans`` in all (a retried
    task counts its scans again; the run's total stays the planned one).
    """

    def __init__(
        self,
        cluster: ClusterConfig,
        client_log: Path,
        expected_scans: int,
        on_submitted: Callable[[Application], None] | None = None,
        on_scans: Callable[[int], None] | None = None,
    ) -> None:
        self.cluster = cluster
        self.client_log = client_log
        self.expected_scans = expected_scans
        self.on_submitted = on_submitted
        self.on_scans = on_scans
        self.application: Application | None = None
        self.reported_scans = 0

    def poll(self) -> None:
        if self.application is None:
            application_id = submitted_application(self.client_log)
            if application_id is None:
                return
            self.application = Application(
                application_id, tracking_url(self.cluster, application_id)
            )
            if self.on_submitted is not None:
                self.on_submitted(self.application)
        scans = job_counter(
            self.cluster, self.application.application_id, COUNTER_GROUP, SCANS_COUNTER
        )
        if scans is not None:
            self._report(min(scans, self.expected_scans))

    def finish(self) -> None:
        """The job succeeded: every planned scan was filtered."""
        self._report(self.expected_scans)

    def _report(self, scans: int) -> None:
        if scans > self.reported_scans:
            if self.on_scans is not None:
                self.on_scans(scans - self.reported_scans)
            self.reported_scans = scans
