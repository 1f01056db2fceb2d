"""Build description of the mfi_control ament_python package (installed by colcon)."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'mfi_control'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE: ['data/*.yaml', 'data/*.json']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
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
            'excitation_node = mfi_control.excitation_node:main',
            'controller_node = mfi_control.controller_node:main',
            'position_controller_node = mfi_control.position_controller_node:main',
        ],
    },
)
