"""Install masl_ros the way colcon lays out an ament_python package."""

from glob import glob
import os

from setuptools import find_packages, setup

PACKAGE = 'masl_ros'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=[PACKAGE, PACKAGE + '.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/params', glob('params/*.yaml')),
        ('share/' + PACKAGE + '/urdf', [f for f in glob('urdf/*') if os.path.isfile(f)]),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='masl_ros developers',
    maintainer_email='masl@example.com',
    description='Model-assisted stochastic learning for robotic assembly, in ROS 2 Jazzy.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ga_driver = masl_ros.nodes.ga_driver:main',
            'controller = masl_ros.nodes.controller:main',
            'model = masl_ros.nodes.model:main',
            'study = masl_ros.studies.__main__:main',
        ],
    },
)
