"""catkin_python_setup() reads this: the Python package lives in src/perception_formation."""

from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(
    **generate_distutils_setup(
        packages=["perception_formation"]
        + ["perception_formation." + sub for sub in ("perception", "fusion", "control", "sim", "nodelets", "tools")],
        package_dir={"": "src"},
    )
)
