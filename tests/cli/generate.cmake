# `mib generate` with the shipped Bandai Namco model on the example clips: the simple case, a keys
# file with a path and a style change, partial keys (examples/keys_partial.json), and every
# bad-input case (exit 1, a message naming the problem, and no output file). Outputs land in the CLI tests' working directory.
set(model "$MIB_SOURCE_DIR/models/bandai-namco.mib")
set(examples "$MIB_SOURCE_DIR/examples")
set(bad_keys "$MIB_SOURCE_DIR/tests/data/keys")

mib_add_cli_test(generate_help EXIT 0 OUTPUT "Examples:" ARGS generate --help)
mib_add_cli_test(generate_walk_to_run EXIT 0
  OUTPUT "key 1 at frame 55: reach error before correction [0-9.]+ cm"
  ARGS generate --model ${model} --from ${examples}/walk_normal.bvh:40
       --to ${examples}/run_normal.bvh:30 --frames 45 -o gen_walk_run.bvh --glb gen_walk_run.glb
       --html gen_walk_run.html)
mib_add_cli_test(generate_keys_file EXIT 0
  OUTPUT "wrote gen_keys\\.bvh: 191 frames at 30 fps \\(10 context, 180 generated\\), 3 keys"
  ARGS generate --model ${model} --keys ${examples}/keys.json -o gen_keys.bvh)
mib_add_cli_test(generate_partial_keys EXIT 0
  OUTPUT "key 2 at frame 100 \\(partial\\): reach error before correction [0-9.]+ cm, [0-9.]+ deg; effectors [0-9.]+ cm \\(max [0-9.]+ cm\\)"
  ARGS generate --model ${model} --keys ${examples}/keys_partial.json -o gen_partial.bvh
       --html gen_partial.html)
mib_add_cli_test(generate_mirrored_key EXIT 0 OUTPUT "wrote gen_mirror\\.bvh"
  ARGS generate --model ${model} --from ${examples}/walk_normal.bvh:40
       --to ${examples}/walk_normal.bvh:50:mirror --frames 30 -o gen_mirror.bvh --no-foot-ik)
mib_add_cli_test(generate_plant_toes EXIT 0 OUTPUT "wrote gen_toes\\.bvh"
  ARGS generate --model ${model} --keys ${examples}/keys.json -o gen_toes.bvh --plant-toes)
mib_add_cli_test(generate_spread_arrival EXIT 0 OUTPUT "wrote gen_spread\\.bvh"
  ARGS generate --model ${model} --keys ${examples}/keys.json -o gen_spread.bvh --spread-arrival)
mib_add_cli_test(generate_no_segment_plants EXIT 0 OUTPUT "wrote gen_no_plants\\.bvh"
  ARGS generate --model ${model} --keys ${examples}/keys.json -o gen_no_plants.bvh
       --no-segment-plants)
mib_add_cli_test(generate_segment_plants_without_foot_ik EXIT 1
  OUTPUT "--no-foot-ik excludes --no-segment-plants"
  ARGS generate --model ${model} --keys ${examples}/keys.json -o gen_plants_bad.bvh
       --no-segment-plants --no-foot-ik)
mib_add_cli_test(generate_plant_toes_without_foot_ik EXIT 1 OUTPUT "--no-foot-ik excludes --plant-toes"
  ARGS generate --model ${model} --keys ${examples}/keys.json -o gen_toes_bad.bvh --plant-toes
       --no-foot-ik)

# Bad input: each leaves no output file behind (checked by the *_no_output tests).
mib_add_cli_test(generate_missing_clip EXIT 1 OUTPUT "--from: nothere\\.bvh: no such file"
  ARGS generate --model ${model} --from nothere.bvh:1 --to ${examples}/run_normal.bvh:30
       --frames 20 -o gen_bad.bvh)
mib_add_cli_test(generate_frame_out_of_range EXIT 1
  OUTPUT "--to: .*run_normal\\.bvh: frame 600 is out of range \\(the clip has frames 0\\.\\.59\\)"
  ARGS generate --model ${model} --from ${examples}/walk_normal.bvh:40
       --to ${examples}/run_normal.bvh:600 --frames 20 -o gen_bad.bvh)
mib_add_cli_test(generate_bad_frame_spec EXIT 1 OUTPUT "expected FILE\\.bvh:FRAME"
  ARGS generate --model ${model} --from ${examples}/walk_normal.bvh --to ${examples}/run_normal.bvh:3
       --frames 20 -o gen_bad.bvh)
mib_add_cli_test(generate_zero_frames EXIT 1 OUTPUT "--frames N \\(N >= 1"
  ARGS generate --model ${model} --from ${examples}/walk_normal.bvh:40
       --to ${examples}/run_normal.bvh:30 --frames 0 -o gen_bad.bvh)
mib_add_cli_test(generate_wrong_skeleton EXIT 1 OUTPUT "not the model's skeleton"
  ARGS generate --model ${model} --from ${examples}/walk_normal.bvh:40
       --to $MIB_SOURCE_DIR/tests/data/bvh/convert_small.bvh:1 --frames 20 -o gen_bad.bvh)
mib_add_cli_test(generate_missing_model EXIT 1 OUTPUT "nothere\\.mib"
  ARGS generate --model nothere.mib --from ${examples}/walk_normal.bvh:40
       --to ${examples}/run_normal.bvh:30 --frames 20 -o gen_bad.bvh)
mib_add_cli_test(generate_times_not_increasing EXIT 1
  OUTPUT "keys\\[1\\]\\.time: expected a time after keys\\[0\\]"
  ARGS generate --model ${model} --keys ${bad_keys}/times_not_increasing.json -o gen_bad.bvh)
mib_add_cli_test(generate_unknown_style EXIT 1
  OUTPUT "unknown style \"sleepy\" \\(the model's styles: dataset-1_normal"
  ARGS generate --model ${model} --keys ${bad_keys}/unknown_style.json -o gen_bad.bvh)
mib_add_cli_test(generate_ambiguous_style EXIT 1
  OUTPUT "ambiguous style \"normal\" \\(the model's styles it matches: dataset-1_normal, dataset-2_normal\\)"
  ARGS generate --model ${model} --keys ${bad_keys}/ambiguous_style.json -o gen_bad.bvh)
mib_add_cli_test(generate_unknown_key EXIT 1 OUTPUT "keys\\[0\\]: unknown key \"tme\""
  ARGS generate --model ${model} --keys ${bad_keys}/unknown_key.json -o gen_bad.bvh)
mib_add_cli_test(generate_json_syntax EXIT 1 OUTPUT "syntax\\.json:3:[0-9]+: invalid JSON"
  ARGS generate --model ${model} --keys ${bad_keys}/syntax.json -o gen_bad.bvh)
# Partial keys: every joint and effector checked against the model, with the key's line.
mib_add_cli_test(generate_partial_unknown_joint EXIT 1
  OUTPUT "partial_unknown_joint\\.json:5: keys\\[1\\]\\.joints: no joint \"LeftFoot\" in the model's skeleton \\(the joints a key can pin: Hips, Hand_L, Hand_R, Foot_L, Foot_R\\)"
  ARGS generate --model ${model} --keys ${bad_keys}/partial_unknown_joint.json -o gen_bad.bvh)
mib_add_cli_test(generate_partial_not_pinnable EXIT 1
  OUTPUT "partial_not_pinnable\\.json:5: keys\\[1\\]\\.joints: \"Head\" cannot be pinned \\(the joints a key can pin: Hips, Hand_L"
  ARGS generate --model ${model} --keys ${bad_keys}/partial_not_pinnable.json -o gen_bad.bvh)
mib_add_cli_test(generate_partial_unknown_effector EXIT 1
  OUTPUT "partial_unknown_effector\\.json:5: keys\\[1\\]\\.effectors: no joint \"RightHand\" in the model's skeleton \\(the model's end effectors: Hand_L, Hand_R, Foot_L, Foot_R\\)"
  ARGS generate --model ${model} --keys ${bad_keys}/partial_unknown_effector.json -o gen_bad.bvh)
mib_add_cli_test(generate_partial_out_of_reach EXIT 1
  OUTPUT "partial_out_of_reach\\.json:5: keys\\[1\\]: effector Hand_R cannot reach its target: [0-9.]+ m out of the reach of its limb \\(from UpperArm_R\\)"
  ARGS generate --model ${model} --keys ${bad_keys}/partial_out_of_reach.json -o gen_bad.bvh)
mib_add_cli_test(generate_partial_not_finite EXIT 1
  OUTPUT "partial_not_finite\\.json: invalid JSON: number overflow parsing '1e999' \\(numbers must be finite\\)"
  ARGS generate --model ${model} --keys ${bad_keys}/partial_not_finite.json -o gen_bad.bvh)
mib_add_cli_test(generate_partial_no_place EXIT 1
  OUTPUT "partial_no_place\\.json:5: keys\\[1\\]: a key without \"clip\" and \"frame\" needs \"place\""
  ARGS generate --model ${model} --keys ${bad_keys}/partial_no_place.json -o gen_bad.bvh)
mib_add_cli_test(generate_partial_pinned_and_effector EXIT 1
  OUTPUT "keys\\[1\\]\\.effectors\\.Hand_R: \"Hand_R\" is also in \"joints\""
  ARGS generate --model ${model} --keys ${bad_keys}/partial_pinned_and_effector.json -o gen_bad.bvh)
mib_add_cli_test(generate_partial_bad_effector EXIT 1
  OUTPUT "keys\\[1\\]\\.effectors\\.Hand_R: expected \\[x, y, z\\] in metres, got \\[0\\.0,1\\.2\\]"
  ARGS generate --model ${model} --keys ${bad_keys}/partial_bad_effector.json -o gen_bad.bvh)
add_test(NAME cli_generate_no_partial_output COMMAND bash -c "test ! -e gen_bad.bvh"
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli_generate_no_partial_output PROPERTIES LABELS cli)
set_tests_properties(cli_generate_no_partial_output PROPERTIES DEPENDS
  "cli_generate_missing_clip;cli_generate_frame_out_of_range;cli_generate_wrong_skeleton;cli_generate_times_not_increasing;cli_generate_unknown_style;cli_generate_json_syntax;cli_generate_partial_unknown_joint;cli_generate_partial_not_pinnable;cli_generate_partial_unknown_effector;cli_generate_partial_out_of_reach;cli_generate_partial_not_finite;cli_generate_partial_no_place;cli_generate_partial_pinned_and_effector;cli_generate_partial_bad_effector")

# The C API example, on the same model.
add_test(NAME cli_c_api_example COMMAND $<TARGET_FILE:mib_c_example> ${PROJECT_SOURCE_DIR}/models/bandai-namco.mib)
set_tests_properties(cli_c_api_example PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "keyframe reached")
