# Installs the rospy libraries (src/cemsac_analysis, src/cemsac_sweep, src/cemsac_env) into the devel/install
# space.
# Called by catkin_python_setup(); do not run it directly.
from setuptools import setup
from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=['cemsac_analysis', 'cemsac_sweep', 'cemsac_env'], package_dir={'': 'src'}))
