"""DAvinCi: Distributed Agents with Collective Intelligence."""

import os
import sys

# numba stamps a cached kernel with its own file only; davinci.jit_cache stamps the package's
# kernels with all their files (they call across files). Functions of others keep numba's order.
os.environ.setdefault(
    "NUMBA_CACHE_LOCATOR_CLASSES",
    "davinci.jit_cache.PackageInTreeLocator,davinci.jit_cache.PackageUserWideLocator,"
    "UserProvidedCacheLocator,InTreeCacheLocator,UserWideCacheLocator,"
    "IPythonCacheLocator,ZipCacheLocator",
)
if "numba.core.config" in sys.modules:  # numba came first: have it read the variable again
    sys.modules["numba.core.config"].reload_config()
