"""ament_python set-up of maple_sim."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE_NAME = 'maple_sim'

setup(
    name=PACKAGE_NAME,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE_NAME: ['py.typed', 'missions/*.yaml', 'robot_models/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE_NAME]),
        ('share/' + PACKAGE_NAME, ['package.xml']),
        ('share/' + PACKAGE_NAME + '/missions', sorted(glob(PACKAGE_NAME + '/missions/*.yaml'))),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    tests_require=['pytest'],
    maintainer='Maple swarm suite developers',
    maintainer_email='maple-swarm@users.noreply.github.com',
    description=(
        'The world: missions in YAML, pymunk physics, RM1.1 sensor models, simulator node.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'simulator = maple_sim.ros.simulator_node:main',
        ],
    },
)
