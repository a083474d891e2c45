"""The run's Fast DDS profile (``harness.dds_profile``) and where the launcher puts it."""

import xml.etree.ElementTree as ElementTree

from fuzzy_apf_nav.harness.dds_profile import (ANNOUNCEMENT_PERIOD_NS, PROFILE_VARIABLE,
                                               profile_environment)
from fuzzy_apf_nav.harness.launcher import run_environment

NS = '{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}'


def test_the_profile_is_written_and_named_for_fast_dds(tmp_path):
    """A default participant profile whose announcement period is 0.5 s, nothing else."""
    env = profile_environment({'PATH': '/bin'}, tmp_path / 'logs')
    root = ElementTree.parse(env[PROFILE_VARIABLE]).getroot()
    participant = root.find(f'{NS}participant')
    assert participant.get('is_default_profile') == 'true'
    period = participant.find(f'{NS}rtps/{NS}builtin/{NS}discovery_config/{NS}leaseAnnouncement')
    assert (period.find(f'{NS}sec').text, period.find(f'{NS}nanosec').text) == (
        '0', str(ANNOUNCEMENT_PERIOD_NS))
    assert len(list(participant.iter())) == 7     # participant, rtps, builtin, ..., nanosec
    assert env['PATH'] == '/bin'


def test_a_profile_of_the_users_own_or_another_middleware_is_left_alone(tmp_path):
    """The user's FASTRTPS_DEFAULT_PROFILES_FILE wins; Cyclone DDS gets no Fast DDS file."""
    own = {PROFILE_VARIABLE: '/etc/my_profile.xml'}
    assert profile_environment(own, tmp_path) == own
    cyclone = {'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'}
    assert profile_environment(cyclone, tmp_path) == cyclone
    assert not list(tmp_path.iterdir())


def test_the_launcher_gives_its_children_the_profile_in_the_run_logs(tmp_path, monkeypatch):
    """``run_environment``: the domain, localhost discovery and the profile in the log folder."""
    monkeypatch.delenv(PROFILE_VARIABLE, raising=False)
    monkeypatch.delenv('RMW_IMPLEMENTATION', raising=False)
    env = run_environment(42, tmp_path / 'logs')
    assert env['ROS_DOMAIN_ID'] == '42'
    assert env[PROFILE_VARIABLE] == str(tmp_path / 'logs' / 'fastdds_profile.xml')
