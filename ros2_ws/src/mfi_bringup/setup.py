"""Build description of the mfi_bringup ament_python package (installed by colcon)."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'mfi_bringup'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['data/*.xml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/scenarios', glob('scenarios/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='MFI flight stack maintainers',
    maintainer_email='mfi.maintainers@example.org',
    description=__doc__,
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'recorder_node = mfi_bringup.recorder_node:main',
            'bag_replay_node = mfi_bringup.bag_replay_node:main',
            'flight_driver_node = mfi_bringup.flight_driver_node:main',
        ],
    },
)
