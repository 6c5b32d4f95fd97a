# Parameters of every bumper_mdp node; loaded by launch/bumper_mdp.launch.py and by
# `bumper-mdp demo`. `/**` applies to all nodes, whatever their namespace; `/**/learner`
# to a node named learner in any namespace (`__ns:=/robot1` too), so one file serves
# every robot.
# What wins: a launch argument given on the command line, then this file, then the
# node's default (the launch passes only the arguments given; a fleet's robots get
# their own seed). A node section here wins over `--ros-args -p`, which rcl files
# under `/**`.
/**:
  ros__parameters:
    # State names are the bumper frame ids; decisions are the reactions, in model order.
    states: [left_bumper, right_bumper]
    decisions: [back_turn_left, back_turn_right]
    # The manoeuvre (executor, operators, recorder, Markov world) keeps its defaults
    # from the code (`ros2 param describe`, docs/interfaces.md); to change it for all:
    # turn_angles: [1.5708, -1.5708]   # heading change per decision, rad, + = left
    # forward_speed: 0.25              # m/s
    # backup_speed: 0.2                # m/s
    # backup_duration: 0.5             # s
    # turn_rate: 2.0                   # rad/s
    enable_stamped_cmd_vel: false
    # How the recorder cuts and pays presentations; the scripted operator draws a new
    # strategy and keyboard_teleop shows the progress by the same count.
    bumps_per_presentation: 30
    payoff: useful_path       # useful_path | coverage | operator_score

# The node sections below hold only what differs from the code's defaults: rcl gives a
# node's own section precedence over `-p`, so a default copied here would silence
# `--ros-args -p`. The commented keys show the defaults (`ros2 param describe`,
# docs/interfaces.md); uncomment one to change it for every such node.
/**/base_sim:
  ros__parameters: {}
  # room_file: ''               # empty: config/rooms/square.yaml
  # model_file: ''              # markov world; empty: config/paper_table1.yaml
  # seed: 0                     # the launch file gives robot I of a fleet seed I - 1
  # time_step: 0.02
  # cmd_vel_timeout: 0.5

/**/scripted_operator:
  ros__parameters: {}
  # strategies: ''              # e.g. "1,1 2,2"; empty: all pure strategies
  # epsilon: 0.0
  # seed: 0                     # as base_sim's

/**/teleop_recorder:
  ros__parameters: {}
  # session_dir: sessions
  # discover: false               # record every reaction's turn (reaction discovery)

/**/learner:
  ros__parameters:
    # one per world (the launch sets `world`), under ROS_HOME (~/.ros) as ROS logs are
    checkpoint: $ROS_HOME/bumper_mdp/learner_{world}.json    # default: '' (not saved)
    # regressor: auto             # auto | transitions | paper
    # forgetting: 1.0
    # prior: 1.0
    # require_identifiable: true
    # exploration: thompson       # none | thompson | epsilon
    # thompson_scale: 0.4
    # Reaction discovery: propose turns never shown, publish reaction_strategy.
    # discover: false
    # reaction_range: [0.7853981633974483, 3.141592653589793]  # 45-180 deg either way
    # reaction_resolution: 0.2617993877991494                  # 15 deg
    # max_trial_share: 0.2

/**/cmd_vel_mux:
  ros__parameters:
    # twist_mux's format, and its habit of listing the sources in the file even where
    # they are the defaults: velocity sources and locks by name; priority 0-255, higher
    # wins; a source silent for its timeout (s) expires; an engaged lock (its Bool
    # true, or its heartbeat older than a timeout > 0) masks lower priorities.
    topics:
      executor: {topic: executor_cmd_vel, timeout: 0.5, priority: 10}
      teleop: {topic: teleop_cmd_vel, timeout: 0.5, priority: 100}
    locks:
      pause_executor: {topic: pause_executor, timeout: 0.0, priority: 50}

/**/scan_bumper:
  ros__parameters: {}
  # Virtual bumpers from sensor_msgs/LaserScan: the zone names are the states, those
  # configured here (defaults fit a 0.17 m robot with its lidar at the centre):
  # zones:
  #   left_bumper: {min_angle: 0.0, max_angle: 1.5708, distance: 0.25,
  #                 release_distance: 0.30}
  #   right_bumper: {min_angle: -1.5708, max_angle: 0.0, distance: 0.25,
  #                  release_distance: 0.30}
  # bump_repeat: 2.0

/**/hazard_relay:
  ros__parameters: {}
  # A Create 3's (TurtleBot 4's) hazard_detection to bumper: its BUMP frames, and the
  # state each is (a head-on hit counts as left, as in the room world).
  # frames: [bump_left, bump_front_left, bump_front_center, bump_front_right, bump_right]
  # states: [left_bumper, left_bumper, left_bumper, right_bumper, right_bumper]
  # release_timeout: 0.5   # s without a report of a frame: released

/**/kobuki_relay:
  ros__parameters: {}
  # A Kobuki's events/bumper to bumper: the state of the left, center, right bumper.
  # states: [left_bumper, left_bumper, right_bumper]

/**/policy_executor:
  ros__parameters: {}
  # initial_strategy: ['']        # decision names, one per state; [''] waits for one
  # turn_limits: [-3.141592653589793, 3.141592653589793]  # turns it runs from reaction_strategy
