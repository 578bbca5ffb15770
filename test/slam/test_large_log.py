"""A long run costs the same per scan at its end as at its start, in bounded memory (issue 13,
point 5; the 20 000-scan version is `make bench`, davinci.bench.large_log)."""

from davinci.bench.large_log import growth, run_large_log

SCANS = 2000


def test_a_2000_scan_run_keeps_its_cost_per_scan_and_its_memory():
    run = run_large_log(SCANS, particles=3, resolution=0.1)
    report = run.result.report
    assert report["scans"] == SCANS and len(run.result.trajectory) == SCANS
    ratios = growth(run)
    # CPU time, not wall time: the machine is shared, and wall time there measures the neighbours.
    # Even CPU time swings with the host: a window is 100 scans of about 3 ms, and the per-scan
    # cost of this very run (the same trajectory every time) rose to 5 ms for a second or two at
    # random points, so some 25 repeats gave ratios of 0.45-1.68 (session 14; docs/slam.md, "Large
    # logs"). 2 is above that noise; a cost that grows with the run is the 20 000-scan bench's.
    assert ratios["cpu_ratio"] < 2.0, report["seconds_per_scan"]
    # Everything the run holds but the scans and the selected path is bounded: the second half of
    # the run adds no more than a small fraction of what the scans take (5.5 MiB here).
    added = run.rss_mib[-1] - run.rss_mib[len(run.rss_mib) // 2 - 1]
    assert added < 0.5 * run.stream_mib, run.rss_mib
