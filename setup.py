"""Tells catkin_python_setup() where the davinci Python package lives (never run by hand).

`catkin_make install` runs it to install the package: every subpackage (find_packages needs an
``__init__.py`` in each) and the gateway's web page, which is not Python.
"""

from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import find_packages, setup

setup(
    **generate_distutils_setup(
        packages=find_packages("src"),
        package_dir={"": "src"},
        package_data={"davinci.gateway": ["static/*"]},
    )
)
