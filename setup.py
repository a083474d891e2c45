"""ament_python package set-up for fuzzy_apf_nav."""

from glob import glob

from setuptools import setup

package_name = 'fuzzy_apf_nav'

setup(
    name=package_name,
    version='0.1.0',
    packages=[
        'fuzzy_apf_nav',
        'fuzzy_apf_nav.basics',
        'fuzzy_apf_nav.robot',
        'fuzzy_apf_nav.method',
        'fuzzy_apf_nav.additions',
        'fuzzy_apf_nav.pipeline',
        'fuzzy_apf_nav.ros',
        'fuzzy_apf_nav.nodes',
        'fuzzy_apf_nav.reporting',
        'fuzzy_apf_nav.harness',
        'fuzzy_apf_nav.tuning',
        'fuzzy_apf_nav.evaluation',
        'fuzzy_apf_nav.evaluation.speed',
        'sim_world',
    ],
    package_data={'sim_world': ['worlds/*.yaml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/robots', glob('config/robots/*.yaml')),
        ('share/' + package_name + '/worlds', glob('sim_world/worlds/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='fuzzy_apf_nav maintainers',
    maintainer_email='maintainers@fuzzy-apf-nav.invalid',
    description='Fuzzy-Artificial Potential Field navigation for a differential-drive robot.',
    license='Apache-2.0',
    extras_require={'test': ['pytest', 'hypothesis']},
    entry_points={
        'console_scripts': [
            'planner = fuzzy_apf_nav.nodes.entry:planner',
            'fuzzy_controller = fuzzy_apf_nav.nodes.entry:fuzzy_controller',
            'pid_controller = fuzzy_apf_nav.nodes.entry:pid_controller',
            'simulator = fuzzy_apf_nav.nodes.entry:simulator',
            'recorder = fuzzy_apf_nav.nodes.entry:recorder',
            'live_view = fuzzy_apf_nav.nodes.entry:live_view',
            'navigate = fuzzy_apf_nav.harness.launcher:main',
            'fuzzy-apf-nav = fuzzy_apf_nav.cli:main',
        ],
    },
)
