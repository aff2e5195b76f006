# Lets catkin put the surf_teacher Python package (src/surf_teacher) on the path of the human_teacher script.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["surf_teacher"], package_dir={"": "src"}))
