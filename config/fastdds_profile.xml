<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile of planar2dof_sim's processes (scripts/env.sh points
  FASTRTPS_DEFAULT_PROFILES_FILE here unless one is set already).

  A reliable writer repairs a sample the transport dropped (a reader matched a moment after
  the write, a busy recorder's full socket) only when its next heartbeat asks the readers
  what they miss: every 3 s by Fast DDS's default. A node stopped within those 3 s waited
  that long at its exit for the repair to be acknowledged. Every 100 ms instead, a dropped
  sample comes again within a tenth of a second; the cost is one small heartbeat message
  per writer per 100 ms.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="planar2dof_sim_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>100000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
