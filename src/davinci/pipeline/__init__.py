"""Building maps from scan streams on a backend: one robot's run or a team's, and their files.

The algorithms live in :mod:`davinci.slam` and :mod:`davinci.team` and know nothing of where they
run; :mod:`davinci.backends` runs their map tasks and reduces; this package drives the two (it is
what the CLI, the server and the benchmarks call).
"""
