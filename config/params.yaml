# Parameters of every planar2dof_sim node and of `simulate --params`.
# Written by `python -m planar2dof_sim.params`; the schema in params.py holds the
# units and ranges (see README). Override any subset in a file of your own.
# /**: every node takes the names it declares; /**/pid_jointN: joint N's PID.
/**:
  ros__parameters:
    gravity: 9.81
    link:
      mass: [1.0, 0.1]
      length: [0.1, 0.1]
      radius: [0.05, 0.02]
    joint:
      k_xy: [1000.0, 1000.0]
      k_z: [5000.0, 1000.0]
      c_xy: [20.0, 20.0]
      c_z: [100.0, 20.0]
      k_tilt: [100.0, 1.0]
      c_tilt: [20.0, 0.01]
      gap: [0.0, 0.0]
    robot_description: ''
    robot_description_file: ''
    compliance_file: ''
    initial_positions: [0.5235987755982988, 0.5235987755982988]
    trajectory:
      start: [0.5235987755982988, 0.5235987755982988]
      via: [0.8186990455255001, 1.6914334846927446]
      via_times: [5.0]
      final: [2.6179938779914944, -0.5235987755982988]
      duration: 10.0
      via_frame: joint
      elbow: positive
      setpoint_window: 100
    control_period: 0.001
    run_duration: 10.0
    plant: {mode: realtime, real_time_factor: 1.0, wait_for_controllers: 0, max_command_age: 5,
      exit_when_done: true, command_timeout: 0.5, realtime_priority: 50, marker_period: 0.02}
    wait_for_recorder: false
    integrator: {method: DOPRI5, rtol: 1.0e-06, atol: 1.0e-09, max_step: 0.000125}
/**/pid_joint1:
  ros__parameters: {kp: 1.0, ki: 4.0, kd: 0.07, derivative_filter_tau: 0.0, effort_limit: 5.0,
    anti_windup: clamp, tracking_time_constant: 0.1}
/**/pid_joint2:
  ros__parameters: {kp: 0.4, ki: 4.0, kd: 0.013, derivative_filter_tau: 0.0, effort_limit: 2.0,
    anti_windup: clamp, tracking_time_constant: 0.1}
