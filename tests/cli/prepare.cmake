# `mib prepare`: datasets from the committed example clips (with and without the synthetic phase
# files in tests/data/prepare/phases), progress and summary, and the messages for bad input.
# Keep "[" and "]" balanced within each OUTPUT regex: CMake does not split lists inside brackets.
set(prepare_profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json")
set(prepare_examples "$MIB_SOURCE_DIR/examples")
set(prepare_phases "$MIB_SOURCE_DIR/tests/data/prepare/phases")

# 3 clips x 59 frame pairs x 2 (mirror); 21 posture bones (joint_Root is above the hips).
mib_add_cli_test(prepare_examples_without_phases EXIT 0
  OUTPUT "^wrote prepare_none\\.mibdata: 354 samples, input 630, output 593 \\(J 21, C 5, P 0, S 0\\), 3 clips, 6 sequences, "
  ARGS prepare -q --profile ${prepare_profile} --data ${prepare_examples} --split all
       --phases none --out prepare_none.mibdata)
mib_add_cli_test(prepare_examples_with_phases EXIT 0
  OUTPUT "^wrote prepare_phases\\.mibdata: 354 samples, input 682, output 649 \\(J 21, C 5, P 2, S 0\\)"
  ARGS prepare -q --profile ${prepare_profile} --data ${prepare_examples} --split all
       --phases ${prepare_phases} --out prepare_phases.mibdata)
mib_add_cli_test(prepare_no_mirror EXIT 0 OUTPUT ": 177 samples, .* 3 clips, 3 sequences, "
  ARGS prepare -q --profile ${prepare_profile} --data ${prepare_examples} --split all
       --phases none --no-mirror --out prepare_no_mirror.mibdata)
mib_add_cli_test(prepare_progress_on_stderr EXIT 0
  OUTPUT "^mib: preparing 3/3 clips \\(100 %\\), [0-9.]+ clips/s, 354 samples, took [0-9]+s$"
  ARGS prepare --profile ${prepare_profile} --data ${prepare_examples} --split all
       --phases none --out prepare_progress.mibdata)

# Errors: each exits 1 with a message that says what is wrong and what to do.
mib_add_cli_test(prepare_missing_phase_file EXIT 1
  OUTPUT "^mib: error: .*/examples/run_normal\\.bvh: no phase file .*/tests/data/prepare/run_normal\\.phases \\(run mib phases first, or pass --skip-missing-phases\\)$"
  ARGS prepare --profile ${prepare_profile} --data ${prepare_examples} --split all
       --phases "$MIB_SOURCE_DIR/tests/data/prepare" --out prepare_missing.mibdata)
mib_add_cli_test(prepare_everything_skipped EXIT 1
  OUTPUT "^mib: error: no samples: every clip was skipped \\(first: .*run_normal\\.bvh: no phase file"
  ARGS prepare -q --profile ${prepare_profile} --data ${prepare_examples} --split all
       --phases "$MIB_SOURCE_DIR/tests/data/prepare" --skip-missing-phases
       --out prepare_skipped.mibdata)
mib_add_cli_test(prepare_styles_need_labels EXIT 1
  OUTPUT "^mib: error: .*run_normal\\.bvh: --styles needs style labels, but there is no run_normal\\.json beside it$"
  ARGS prepare --profile ${prepare_profile} --data ${prepare_examples} --split all
       --phases none --styles --out prepare_styles.mibdata)
mib_add_cli_test(prepare_bad_split EXIT 1 OUTPUT "^mib: error: --split valid: expected train, test or all$"
  ARGS prepare --profile ${prepare_profile} --data ${prepare_examples} --split valid
       --phases none --out prepare_bad.mibdata)
mib_add_cli_test(prepare_empty_split EXIT 1
  OUTPUT "^mib: error: no clips in the test split of .*examples \\(3 \\.bvh files found\\)$"
  ARGS prepare --profile ${prepare_profile} --data ${prepare_examples} --split test
       --phases none --out prepare_bad.mibdata)
mib_add_cli_test(prepare_missing_data EXIT 1 OUTPUT "^mib: error: .*/nowhere: no such file or folder$"
  ARGS prepare --profile ${prepare_profile} --data "$MIB_SOURCE_DIR/nowhere" --split all
       --phases none --out prepare_bad.mibdata)
mib_add_cli_test(prepare_missing_phase_folder EXIT 1
  OUTPUT "^mib: error: --phases nowhere: no such folder \\(give a phase folder, or none\\)$"
  ARGS prepare --profile ${prepare_profile} --data ${prepare_examples} --split all
       --phases nowhere --out prepare_bad.mibdata)
mib_add_cli_test(prepare_bad_offsets EXIT 1
  OUTPUT "^mib: error: --offset-min 0 / --offset-max 60: need 0 < min <= max$"
  ARGS prepare --profile ${prepare_profile} --data ${prepare_examples} --split all
       --phases none --offset-min 0 --out prepare_bad.mibdata)
mib_add_cli_test(prepare_profile_does_not_fit EXIT 1
  OUTPUT "^mib: error: .*run_normal\\.bvh: profile field \"facing\\.left_hip\" names bone \"LeftUpLeg\", which the skeleton does not have$"
  ARGS prepare --profile "$MIB_SOURCE_DIR/profiles/lafan1.json" --data ${prepare_examples}
       --split all --phases none --out prepare_bad.mibdata)
mib_add_cli_test(prepare_needs_out EXIT 1 OUTPUT "--out is required"
  ARGS prepare --profile ${prepare_profile} --data ${prepare_examples} --split all --phases none)
