"""The Fast DDS profile of a run's processes: each participant announces itself every 0.5 s.

A run starts six participants at once (the launcher's observer and five nodes). With Fast DDS's
default announcement period, 3 s, the launcher's view of the graph was completed only by the
next announcement, seconds after every node was up (docs/experiments.md, "The events executor
in every node, a writer-side start and quicker discovery").

Contract of :func:`profile_environment`: it returns ``env`` with ``FASTRTPS_DEFAULT_PROFILES_FILE``
naming a profile it wrote into ``folder``, unless ``env`` already names a profile file (the
user's own wins) or selects another middleware than Fast DDS (``RMW_IMPLEMENTATION``), where it
returns ``env`` unchanged. The profile only shortens the announcement period; every other
setting stays Fast DDS's default.
"""

from pathlib import Path

#: The variable Fast DDS 2 (ROS 2 Jazzy) reads its default XML profiles from.
PROFILE_VARIABLE = 'FASTRTPS_DEFAULT_PROFILES_FILE'
#: The participants' announcement period (Fast DDS ``leaseAnnouncement``), nanoseconds.
ANNOUNCEMENT_PERIOD_NS = 500_000_000
PROFILE_NAME = 'fastdds_profile.xml'
PROFILE = f"""<?xml version="1.0" encoding="UTF-8" ?>
<!-- fuzzy_apf_nav: the run's participants announce themselves every
     {ANNOUNCEMENT_PERIOD_NS / 1e9} s (Fast DDS default: 3 s), so the graph is discovered soon. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="fuzzy_apf_nav_run" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseAnnouncement>
            <sec>0</sec>
            <nanosec>{ANNOUNCEMENT_PERIOD_NS}</nanosec>
          </leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
"""


def profile_environment(env, folder):
    """Return ``env`` with the run's profile (module text), written into ``folder``."""
    if env.get(PROFILE_VARIABLE) or env.get('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp') not in (
            '', 'rmw_fastrtps_cpp'):
        return env
    path = Path(folder) / PROFILE_NAME
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(PROFILE)
    return {**env, PROFILE_VARIABLE: str(path)}
