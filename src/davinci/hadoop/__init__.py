"""Real Apache Hadoop for DAvinCi: a pseudo-distributed HDFS + YARN cluster and pydoop jobs.

The jars come from Maven Central (hadoop/pom.xml), the ``hadoop`` launcher and configuration
templates from hadoop/; this package renders a cluster's configuration, runs its daemons, and
submits FastSLAM as MapReduce jobs through pydoop. See docs/hadoop.md.
"""

from davinci.hadoop.cluster import ClusterConfig, default_state_dir
from davinci.hadoop.errors import HadoopError
from davinci.store.hdfs import HdfsUnavailableError

__all__ = ["ClusterConfig", "HadoopError", "HdfsUnavailableError", "default_state_dir"]
