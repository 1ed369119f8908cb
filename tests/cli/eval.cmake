# `mib eval`: both protocols on the committed walker fixture, the LaFAN1 benchmark on the data root,
# and the messages for bad flags and missing files.
# Keep "[" and "]" balanced within each OUTPUT regex: CMake does not split lists inside brackets.
set(walker "$MIB_SOURCE_DIR/tests/data/eval/walker.bvh")
set(walker_profile "$MIB_SOURCE_DIR/tests/data/eval/walker_profile.json")

# Committed fixtures: the walker's motion is linear, so interpolation scores exactly 0.
# grep -E matches line by line: each OUTPUT regex describes one line.
mib_add_cli_test(eval_lafan1_fixture EXIT 0
  OUTPUT "^  interpolation +0\\.00000 +0\\.00000 +0\\.00000 +0\\.00000$"
  ARGS eval -q --train ${walker} --test ${walker} --baseline interp)
mib_add_cli_test(eval_long_fixture EXIT 0
  OUTPUT "^  zero-velocity +31\\.0000 +61\\.0000$"
  ARGS eval -q --protocol long --profile ${walker_profile} --lengths 30,60
       --train ${walker} --test ${walker} --baseline interp,zerovel)
mib_add_cli_test(eval_long_writes_json_and_report EXIT 0
  OUTPUT "wrote eval_long\\.md and 8 figures beside it"
  ARGS eval -q --protocol long --profile ${walker_profile} --lengths 30,60
       --train ${walker} --test ${walker} --baseline interp --baseline zerovel
       --json eval_long.json --report eval_long.md)
mib_add_cli_test(eval_progress_on_stderr EXIT 0
  OUTPUT "^mib: evaluating n=45 zerovel 12/12 windows \\(100 %\\), [0-9]+ windows/s, took 0s$"
  ARGS eval --train ${walker} --test ${walker} --baseline zerovel)

# Errors: each exits 1 with a message that says what to do.
mib_add_cli_test(eval_needs_train EXIT 1 OUTPUT "--train is required"
  ARGS eval --test ${walker} --baseline interp)
mib_add_cli_test(eval_needs_a_method EXIT 1
  OUTPUT "mib: error: nothing to evaluate: give --baseline interp\\|zerovel"
  ARGS eval --train ${walker} --test ${walker})
mib_add_cli_test(eval_unknown_baseline EXIT 1 OUTPUT "--baseline: spline not in \\{interp,zerovel\\}"
  ARGS eval --train ${walker} --test ${walker} --baseline spline)
mib_add_cli_test(eval_unknown_protocol EXIT 1 OUTPUT "--protocol: short not in \\{lafan1,long\\}"
  ARGS eval --protocol short --train ${walker} --test ${walker} --baseline interp)
mib_add_cli_test(eval_model_missing EXIT 1
  OUTPUT "mib: error: --model m\\.mib: no such file"
  ARGS eval --train ${walker} --test ${walker} --model m.mib)
mib_add_cli_test(eval_missing_file EXIT 1
  OUTPUT "mib: error: .*missing\\.bvh: no such file or folder"
  ARGS eval --train ${walker} --test "$MIB_SOURCE_DIR/tests/data/eval/missing.bvh"
       --baseline interp)
mib_add_cli_test(eval_length_too_long_for_lafan1 EXIT 1
  OUTPUT "transition length 60 does not fit the lafan1 protocol's 65-frame windows"
  ARGS eval --train ${walker} --test ${walker} --baseline interp --lengths 60)
mib_add_cli_test(eval_bad_length EXIT 1 OUTPUT "--lengths"
  ARGS eval --train ${walker} --test ${walker} --baseline interp --lengths 0)
mib_add_cli_test(eval_mixed_skeletons EXIT 1 OUTPUT "must share one skeleton"
  ARGS eval --train ${walker} --test "$MIB_SOURCE_DIR/tests/data/eval/slide.bvh"
       --baseline interp)
mib_add_cli_test(eval_not_bvh EXIT 1 OUTPUT "mib: error: .*walker_profile\\.json:1:1"
  ARGS eval --train ${walker} --test ${walker_profile} --baseline interp)

# Data root (skipped without it): the LaFAN1 theme classes of subject 4 appear in the output JSON.
mib_add_cli_test(eval_lafan1_data_classes EXIT 0
  OUTPUT "wrote eval_lafan1\\.json"
  ARGS eval -q --train "$MIB_DATA/lafan1/full/walk4_subject1.bvh"
       --test "$MIB_DATA/lafan1/full/obstacles3_subject4.bvh" --baseline interp
       --json eval_lafan1.json)
mib_add_cli_test(eval_splits_leave_no_test_files EXIT 1
  OUTPUT "mib: error: --splits: none of the test files is in the test split"
  ARGS eval --splits --train ${walker} --test ${walker} --baseline interp)

# One model file twice: its rows could not be told apart.
mib_add_cli_test(eval_same_model_twice EXIT 1
  OUTPUT "would both be reported as \"models-bandai-namco\""
  ARGS eval --train ${walker} --test ${walker} --model "$MIB_SOURCE_DIR/models/bandai-namco.mib"
       --model "$MIB_SOURCE_DIR/models/bandai-namco.mib")
# Ablation variants of a model (the shipped default on the example clips): ego-centric only
# (Table 2) and the true root path as the user's path at a given tau (Table 4), one row each.
mib_add_cli_test(eval_model_variants EXIT 0
  OUTPUT "^  model bandai-namco \\(ego-centric only, true path, tau 1\\) +[0-9.]+$"
  ARGS eval -q --protocol long --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json" --lengths 30
       --train "$MIB_SOURCE_DIR/examples/walk_normal.bvh"
       --test "$MIB_SOURCE_DIR/examples/run_normal.bvh"
       --model "$MIB_SOURCE_DIR/models/bandai-namco.mib" --trajectory-control 1
       --ground-truth-path --compare-bidirectional --threads 1)
# The foot IK ablation: one row per mode, named by it (the default, feet, has no suffix).
mib_add_cli_test(eval_foot_ik_variants EXIT 0
  OUTPUT "^  model bandai-namco \\(foot IK ankles\\) +[0-9.]+$"
  ARGS eval -q --protocol long --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json" --lengths 30
       --train "$MIB_SOURCE_DIR/examples/walk_normal.bvh"
       --test "$MIB_SOURCE_DIR/examples/run_normal.bvh"
       --model "$MIB_SOURCE_DIR/models/bandai-namco.mib" --foot-ik off,ankles,toes --threads 1)
mib_add_cli_test(eval_foot_ik_unknown_mode EXIT 1
  OUTPUT "--foot-ik heels: expected off, ankles, feet, toes or output-toes"
  ARGS eval --train ${walker} --test ${walker} --model "$MIB_SOURCE_DIR/models/bandai-namco.mib"
       --foot-ik heels)
# The inertialization ablation: one row per value, named by it (the default has no suffix).
mib_add_cli_test(eval_inertialization_variants EXIT 0
  OUTPUT "^  model bandai-namco \\(inertialization 0 s\\) +[0-9.]+$"
  ARGS eval -q --protocol long --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json" --lengths 30
       --train "$MIB_SOURCE_DIR/examples/walk_normal.bvh"
       --test "$MIB_SOURCE_DIR/examples/run_normal.bvh"
       --model "$MIB_SOURCE_DIR/models/bandai-namco.mib" --inertialization 0,0.25 --threads 1)
mib_add_cli_test(eval_inertialization_out_of_range EXIT 1
  OUTPUT "--inertialization -1: expected seconds in \\[0, 10\\]"
  ARGS eval --train ${walker} --test ${walker} --model "$MIB_SOURCE_DIR/models/bandai-namco.mib"
       --inertialization -1)
# The touchdown-speed ablation: one row per value, named by it (the default has no suffix).
mib_add_cli_test(eval_touchdown_speed_variants EXIT 0
  OUTPUT "^  model bandai-namco \\(no touchdown speed\\) +[0-9.]+$"
  ARGS eval -q --protocol long --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json" --lengths 30
       --train "$MIB_SOURCE_DIR/examples/walk_normal.bvh"
       --test "$MIB_SOURCE_DIR/examples/run_normal.bvh"
       --model "$MIB_SOURCE_DIR/models/bandai-namco.mib" --touchdown-speed 0,2 --threads 1)
mib_add_cli_test(eval_touchdown_speed_out_of_range EXIT 1
  OUTPUT "--touchdown-speed 30: expected m/s in \\[0, 20\\]"
  ARGS eval --train ${walker} --test ${walker} --model "$MIB_SOURCE_DIR/models/bandai-namco.mib"
       --touchdown-speed 30)
# Run-time features switched off one at a time: one row each, named by what it lacks.
mib_add_cli_test(eval_without_variants EXIT 0
  OUTPUT "^  model bandai-namco \\(planted feet blended into the key\\) +[0-9.]+$"
  ARGS eval -q --protocol long --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json" --lengths 30
       --train "$MIB_SOURCE_DIR/examples/walk_normal.bvh"
       --test "$MIB_SOURCE_DIR/examples/run_normal.bvh"
       --model "$MIB_SOURCE_DIR/models/bandai-namco.mib" --without toe-floor,feet-blend
       --threads 1)
mib_add_cli_test(eval_without_both_at_once EXIT 0
  OUTPUT "^  model bandai-namco \\(toes may sink below the floor, planted feet blended into the key\\) +[0-9.]+$"
  ARGS eval -q --protocol long --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json" --lengths 30
       --train "$MIB_SOURCE_DIR/examples/walk_normal.bvh"
       --test "$MIB_SOURCE_DIR/examples/run_normal.bvh"
       --model "$MIB_SOURCE_DIR/models/bandai-namco.mib" --without toe-floor+feet-blend
       --threads 1)
# Each model also with the arrival error spread over the segment.
mib_add_cli_test(eval_compare_arrival_spread EXIT 0
  OUTPUT "^  model bandai-namco \\(arrival error spread over the segment\\) +[0-9.]+$"
  ARGS eval -q --protocol long --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json" --lengths 30
       --train "$MIB_SOURCE_DIR/examples/walk_normal.bvh"
       --test "$MIB_SOURCE_DIR/examples/run_normal.bvh"
       --model "$MIB_SOURCE_DIR/models/bandai-namco.mib" --compare-arrival-spread
       --threads 1)
mib_add_cli_test(eval_without_unknown_feature EXIT 1
  OUTPUT "--without: toe-plant: expected toe-floor, feet-blend, foot-release, segment-plants, or several joined by \\+"
  ARGS eval --train ${walker} --test ${walker} --model "$MIB_SOURCE_DIR/models/bandai-namco.mib"
       --without toe-plant)
mib_add_cli_test(eval_variants_need_a_model EXIT 1
  OUTPUT "--trajectory-control, --ground-truth-path, --compare-bidirectional, --compare-arrival-spread, --without, --foot-ik, --inertialization and --touchdown-speed need --model"
  ARGS eval --train ${walker} --test ${walker} --baseline interp --ground-truth-path)
mib_add_cli_test(eval_tau_out_of_range EXIT 1
  OUTPUT "--trajectory-control 2: expected values in \\[0, 1\\]"
  ARGS eval --train ${walker} --test ${walker} --model "$MIB_SOURCE_DIR/models/bandai-namco.mib"
       --trajectory-control 2)
