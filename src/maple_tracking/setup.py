"""ament_python set-up of maple_tracking."""

from setuptools import find_packages, setup

PACKAGE_NAME = 'maple_tracking'

setup(
    name=PACKAGE_NAME,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE_NAME: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE_NAME]),
        ('share/' + PACKAGE_NAME, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    tests_require=['pytest'],
    maintainer='Maple swarm suite developers',
    maintainer_email='maple-swarm@users.noreply.github.com',
    description=(
        'The overhead camera: mission objectives and the tracking / scoring node.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'lab_tracker = maple_tracking.ros.lab_tracking_node:main',
            'tracker = maple_tracking.ros.tracking_node:main',
        ],
    },
)
