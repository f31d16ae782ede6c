"""ament_python set-up of maple_design."""

from setuptools import find_packages, setup

PACKAGE_NAME = 'maple_design'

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
        'Episodes, Iterated F-race, recording and replay, studies, command-line tools.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'check = maple_design.ros.check_node:main',
            'deploy = maple_design.cli.deploy:main',
            'echo = maple_design.ros.echo_node:main',
            'episode = maple_design.cli.episode:main',
            'live_view = maple_design.ros.live_view_node:main',
            'race = maple_design.cli.race:main',
            'recorder = maple_design.ros.recorder_node:main',
            'replay = maple_design.ros.replay_node:main',
            'study = maple_design.cli.study:main',
        ],
    },
)
