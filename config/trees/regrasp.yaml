# The regrasp task tree: tick loop, attempt bounds and skill parameters.
# What each value does and why; the measurements behind them are in docs/results.md ("The tree config on the
# validation split"). Tune on the validation split only (regrasp bench paper --split validation --tree-config F).
tick_hz: 20.0                 # tick rate of the tree [Hz]
timeout_s: 900.0              # wall-clock bound of one run [s]
workers: 2                    # worker threads for the skills' heavy work (one under the lockstep clock)
attempts:                     # bounded retries: the tree always ends
  replan: 3                   # re-perceive and re-plan after grasp_missed / object_dropped / handover_infeasible from refine
                              # / functional_grasp_missed once RetryHandover gave up / refinement_failed once
                              # OtherViewPose gave up (the object is put back first): a missed first grasp and one more
                              # miss or drop still leave an attempt
  perceive: 3                 # re-capture after perception failures / registration_diverged
  planning: 5                 # re-sample with more virtual cameras after no_supportive_grasp / handover_infeasible
                              # (1, 3, 5, 7, 9 cameras): the grasps that keep the functional grasp free are few
  view: 3                     # other view poses after refinement_failed
  handover: 3                 # measure the held object again and hand it over again after functional_grasp_missed
n_cameras: 1                  # virtual top cameras of the first grasp sampling
n_cameras_step: 2             # added per planning retry
direct: true                  # try the direct functional grasp from the table first
skills:                       # per-skill parameter overrides: {skill: {param: value}}
  sample:
    side_finger_offset_m: 0.0        # the spray bottle's side fingers need not both land on its surface (its body is
                                     # narrow between the trigger and the bottom)
    keep_out_radius_m: 0.0           # grasps near the trigger are sampled; Algorithm 1 keeps the gripper off it
                                     # (plan_handover.min_functional_distance_m)
  observe:
    max_seconds: 1.0          # view-pose search budget [s]: the first feasible pose can be the 100th candidate
    max_evaluations: 4000     # the same budget in candidates tried, for deterministic runs (the lockstep clock):
                              # a search that never stops early tries ~4000 in 1 s (training scenes, idle core)
  plan_handover:
    max_seconds: 0.25                # return the best handover so far after 0.25 s: on the planning bench's scenes the
                                     # same grasp and cost as the full search, which takes up to 0.85 s
    max_evaluations: 600             # the same budget in candidates T_j, for deterministic runs (the lockstep clock): the
                                     # spray bottle's searches take ~2300/s (training scenes, idle core)
    min_functional_distance_m: 0.08  # keep the supportive gripper off the trigger / handle the right hand takes
    object_up_tolerance_deg: 30.0    # hand the object over upright, as the functional grasp was made and tested
    palm_facing_world: [0.0, 1.0, 0.0]  # half the upright samples turn the right palm toward the robot's left
    quality_weight: 0.5              # prefer firm supportive grasps: + 0.5 (1 - quality / best) to Eq. 2
    centre_weight: 0.0               # grasps near the centroid (less torque to turn it) leave the hands no room: off
  handover:
    carry_speed: 0.5                 # share of the velocity limits while the left hand carries the object
    remeasure: true                  # in-hand ICP again at the handover pose: is the object still there?
    follow_remeasure: false          # and move f* with it (noisier there than at the view pose)
    verify_lift_m: 0.05              # the right hand lifts the object 5 cm before its hold is checked: an object left
                                     # resting on the table beside the fingers stays behind instead of passing for held
    moved_deg: 12.0                  # a re-measurement turned this far from the refined pose: measure it again (the grasp
                                     # holds a few degrees; a larger turn makes the right hand miss the trigger)
    moved_m: 0.05                    # its translation there reads about a centimetre more than the truth
    remeasure_min_fitness: 0.5       # fits there stay near 0.6 (the model fits that side less well), even from the truth
    remeasure_max_deg: 45.0          # and the object can turn far on the way
  refine:
    min_correction_deg: 7.0          # a smaller in-hand correction (and under 6 mm) is within the measurement's own
    min_correction_m: 0.006          # error: the grasp's estimate stays
categories:                   # per-category overrides on top of skills: {category: {skill: {param: value}}}
  watering_can:
    sample:
      side_finger_offset_m: 0.032    # both side fingers on the can's surface: a first hold by all three fingers, which
                                     # keeps the can from turning in the gripper
    plan_handover:
      n_transforms: 160              # with the closed-hand check fewer transforms leave the can without a handover
      max_evaluations: 1000          # 160 T_j per grasp: ~4100 candidates/s (training scenes, idle core)
      closed_hand_check: true        # the right fingers closed around the handle keep off the left gripper: fingers that
                                     # meet it at the handover lose the can
    handover:
      squeeze_on_release: true       # the right hand closes again as the left lets go, on the can settling into it
    register:
      functional_weight: 20.0        # fit the handle region first (model points within ~4 cm weigh up to 21x): on the
                                     # training views the functional point 3.9 mm off median (leave-one-instance-out,
                                     # its calibration refitted for it: python -m executive.tools.functional_calibration
                                     # --category watering_can --seed 0 --functional-weight 20) against 6.9 unweighted.
                                     # Not for the spray bottle: its pose turns more off. A calibration fitted for another
                                     # weight is refused at load
