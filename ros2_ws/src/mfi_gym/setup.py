"""Build description of the mfi_gym ament_python package (installed by colcon)."""

from setuptools import find_packages, setup

PACKAGE = 'mfi_gym'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='MFI flight stack maintainers',
    maintainer_email='mfi.maintainers@example.org',
    description=__doc__,
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
)
