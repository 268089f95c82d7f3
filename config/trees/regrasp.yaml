# The regrasp task tree: tick loop, attempt bounds and skill parameters.
tick_hz: 20.0                 # tick rate of the tree [Hz]
timeout_s: 900.0              # wall-clock bound of one run [s]
workers: 2                    # worker threads for the skills' heavy work
attempts:                     # bounded retries: the tree always ends
  replan: 3                   # re-perceive and re-plan after grasp_missed / object_dropped / handover_infeasible from refine
                              # / functional_grasp_missed once RetryHandover gave up / refinement_failed once
                              # OtherViewPose gave up (the object is put back first);
                              # 2 left light_green runs ending after a missed first grasp and one more miss or drop
  perceive: 3                 # re-capture after perception failures / registration_diverged
  planning: 5                 # re-sample with more virtual cameras after no_supportive_grasp / handover_infeasible
                              # (1, 3, 5, 7, 9 cameras: the spray grasp with the palm closer and the can's grasps with
                              # both side fingers on it find fewer handovers; a light_green scene found none in three)
  view: 3                     # other view poses after refinement_failed
  handover: 3                 # measure the held object again and hand it over again after functional_grasp_missed
n_cameras: 1                  # virtual top cameras of the first grasp sampling
n_cameras_step: 2             # added per planning retry
direct: true                  # try the direct functional grasp from the table first
skills:                       # per-skill parameter overrides: {skill: {param: value}}
  sample:
    side_finger_offset_m: 0.0        # off: requiring both side fingers (B, C: pads 19-45 mm either side of finger A) on the
                                     # registered surface at 32 mm ended functional in 2 of 14 white demos against 3 of 8
                                     # without, and gave three-finger holds no more often (6 of 14 against 4 of 8)
    keep_out_radius_m: 0.0           # off with it (0.08 = plan_handover.min_functional_distance_m was tried together)
    open_clearance_m: 0.0            # the spray bottle's gripper opens fully (the open preset) and its fingers' sweep is
    sweep: false                     # not checked: with both (as for the can) white demos S = 0..4 ended 0 of 5, three of
                                     # them handover_infeasible with 8-16 of 12-16 sampled grasps near the trigger
  grasp:
    side_regrasp_m: 0.015            # one side finger closed on nothing on the table: open, shift 15 mm toward the other,
    side_regrasp_tries: 2            # close again (with the gripper's release: white first holds by all three 6 of 8)
    side_regrasp_categories: [spray_bottle]  # the can's shifted grasps missed it on the table in 3 of 4
  observe:
    max_seconds: 1.0          # view-pose search budget [s]: the first feasible pose can be the 100th candidate
    max_evaluations: 4000     # the same budget in candidates tried, for deterministic runs (the lockstep clock):
                              # a search that never stops early tries ~4000 in 1 s (training scenes, idle core)
  plan_handover:
    n_transforms: 64                 # T_j per supportive grasp: 24 left the white bottle infeasible in 2 of 8 seeds
    max_seconds: 0.25                # return the best handover so far after 0.25 s: over the planning bench's 11 found
                                     # scenes the same grasp and cost as the full search, which took up to 0.85 s
    max_evaluations: 600             # the same budget in candidates T_j, for deterministic runs (the lockstep clock): the
                                     # spray bottle's searches take ~2300/s, 575 and 942 when 0.25 s ended two (training
                                     # scenes, 64 T_j per grasp, idle core)
    min_functional_distance_m: 0.08  # keep the supportive gripper off the trigger / handle the right hand takes
    object_up_tolerance_deg: 30.0    # hand the object over upright, as the functional grasp was made and tested
    palm_facing_world: [0.0, 1.0, 0.0]  # half the upright samples turn the right palm toward the robot's left
    quality_weight: 0.5              # prefer firm supportive grasps: + 0.5 (1 - quality / best) to Eq. 2
    centre_weight: 0.0               # grasps near the centroid (less torque to turn it) left the hands no room: off
    closed_hand_check: false         # the spray bottle's closed fingers (targets past where they stop on it) met the left
                                     # gripper at q* in 4 of 6 in-hand re-plans of white demos S = 0..5 with it on, all
                                     # three of S = 0 ending handover_infeasible (2 of 6 functional, as without): off
  handover:
    carry_speed: 0.5                 # share of the velocity limits while the left hand carries the object
    remeasure: true                  # in-hand ICP again at the handover pose: is the object still there?
    follow_remeasure: false          # and move f* with it (noisier there than at the view pose)
    squeeze_on_release: true         # the right hand closes again as the left lets go (white: held 4 of 6, against 2 of 6)
    verify_lift_m: 0.05              # the right hand lifts the object 5 cm before its hold is checked (A/B: see README)
    moved_deg: 12.0                  # a re-measurement turned this far from the refined pose: measure it again (the grasp
                                     # holds ~4 deg; turns of 11 and 18 deg went unanswered at 25 and the bottle fell)
    moved_m: 0.05                    # its translation there reads 8-16 mm more than the truth (ten traced runs)
    remeasure_min_fitness: 0.5       # fits there reach ~0.6 (the model fits that side less well), even from the truth
    remeasure_max_deg: 45.0          # and turns of 24-110 deg happened on the way (traced runs)
  refine:
    min_correction_deg: 7.0          # a smaller in-hand correction (and under 6 mm) is within the measurement's own
    min_correction_m: 0.006          # error: the grasp's estimate stays (it moved 1-6 mm estimates to 7-9 mm)
categories:                   # per-category overrides on top of skills: {category: {skill: {param: value}}}
  watering_can:
    sample:
      open_clearance_m: 0.015        # open only 15 mm wider than the grasp on either side, and keep the grasps whose
      sweep: true                    # fingers then close onto their contacts without meeting the handle or the spout:
                                     # from the open preset finger A came down on the can's handle bar in all 15 first
                                     # grasps replayed from light_green demos (7 held through the lift); with both, the
                                     # first grasp held the can through the lift in 22 of 24 demos (20 by all three)
      side_finger_offset_m: 0.032    # both side fingers on the can's surface: in light_green demos the first supportive
                                     # hold began with two fingers in 2 of 15 runs (5 of 8 without), kept all three
                                     # throughout in 4 of 15 (1 of 8), turned under 12 deg in 6 of 15 (1 of 8); but
                                     # per run as many drops from either hand and misses on the table (22 runs: 0.45,
                                     # 0.45, 0.64; 8 without: 0.38, 0.5, 0.63), functional 1 of 22 (0 of 8)
    plan_handover:
      n_transforms: 160              # with the check, 64 left S = 0, 1, 12, 15 handover_infeasible; 160: 2 of them
                                     # functional (0.22 s for one search against 0.07-0.10)
      max_evaluations: 1000          # 160 T_j per grasp: ~4100 candidates/s, 887-1440 when 0.25 s ended three searches
                                     # (training scenes, idle core)
      closed_hand_check: true        # the right fingers closed around the handle keep off the left gripper: with the new
                                     # can grasp alone (S = 12..15) the 3 right-hand closes whose fingers met the left
                                     # gripper's lost the can, the 3 that did not held it; with the check S = 12..17
                                     # ended functional 4 of 6 at the first handover (0 of 6 on the old grasp)
    handover:
      remeasure: false               # the re-measurement at the handover pose: over 18 of them in light_green demos the
                                     # can had moved 0.7 mm / 1.0 deg median in the gripper since the view pose, the
                                     # estimate said 20.4 mm / 8.4 deg; its 5 back-offs (moved_deg) were all false, and
                                     # the one true turn of 25 deg read 8 deg. Without it the camera check stays
    register:
      functional_weight: 20.0        # fit the handle region first (model points within ~4 cm weigh up to 21x): on the
                                     # training views the functional point 3.9 mm off median (leave-one-instance-out,
                                     # its calibration refitted for it: python -m executive.tools.functional_calibration
                                     # --category watering_can --seed 0 --functional-weight 20) against 6.9 unweighted.
                                     # Not for the spray bottle: 4.7 against 5.8 mm there, but its pose turned 3.3 deg
                                     # off median (max 11.3) against 2.8 (6.7). A calibration fitted for another
                                     # weight is refused at load
