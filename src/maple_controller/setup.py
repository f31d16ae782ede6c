"""ament_python set-up of maple_controller."""

from setuptools import find_packages, setup

PACKAGE_NAME = 'maple_controller'

setup(
    name=PACKAGE_NAME,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={PACKAGE_NAME: ['py.typed'], PACKAGE_NAME + '.contract': ['msg/*/*.msg']},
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
        'The robot: RM1.1 interface, keyed randomness, modules, architectures, controller node.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'bridge = maple_controller.ros.bridge_node:main',
            'calibrate = maple_controller.ros.calibrate_node:main',
            'controller = maple_controller.ros.controller_node:main',
        ],
    },
)
