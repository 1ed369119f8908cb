# `mib contact-phases` and `mib plot-phases`: help, the committed fixtures, the data root, and the
# messages for bad input.
# Keep "[" and "]" balanced within each OUTPUT regex: CMake does not split lists inside brackets.
set(walker "$MIB_SOURCE_DIR/tests/data/eval/walker.bvh")
set(walker_profile "$MIB_SOURCE_DIR/tests/data/eval/walker_profile.json")
set(steps "$MIB_SOURCE_DIR/tests/data/phases/square_steps.phases")
set(bandai_walk "$MIB_DATA/bandai-namco/dataset-1/data/dataset-1_walk_normal_001.bvh")

mib_add_cli_test(contact_phases_help EXIT 0
  OUTPUT "--split TEXT:\\{train,test,all\\}"
  ARGS contact-phases --help)
mib_add_cli_test(plot_phases_help EXIT 0
  OUTPUT "rsvg-convert -o walk\\.png walk\\.svg"
  ARGS plot-phases --help)
mib_add_cli_test(main_help_lists_phase_commands EXIT 0
  OUTPUT "contact-phases +Contact-based phases"
  ARGS --help)

# Committed fixtures: the walker glides on planted feet, so its channels are silent, but it runs.
mib_add_cli_test(contact_phases_fixture EXIT 0
  OUTPUT "^mib: wrote the phases of 1 clip \\(320 frames, original and mirrored\\) into contact_phases_fixture in [0-9]+s$"
  ARGS contact-phases -q --profile ${walker_profile} --data ${walker} --out contact_phases_fixture)
mib_add_cli_test(contact_phases_progress EXIT 0
  OUTPUT "^mib: contact phases \\(all split, 2 threads\\) 1/1 clips \\(100 %\\), [0-9]+ clips/s, took 0s$"
  ARGS contact-phases --profile ${walker_profile} --data ${walker} --out contact_phases_progress)
mib_add_cli_test(plot_phases_fixture EXIT 0
  OUTPUT "^mib: wrote plot_phases_fixture\\.svg$"
  ARGS plot-phases --phases ${steps} --phases ${steps} --names Hips,LeftFoot,RightFoot --manifold
       --from 0.5 --to 2.5 -o plot_phases_fixture.svg)

# Data root (skipped without it).
mib_add_cli_test(contact_phases_bandai_walk EXIT 0
  OUTPUT "wrote the phases of 1 clip \\(390 frames, original and mirrored\\)"
  ARGS contact-phases -q --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json"
       --data ${bandai_walk} --out contact_phases_bandai_walk)
mib_add_cli_test(contact_phases_test_split EXIT 0
  OUTPUT "wrote the phases of 1 clip \\([0-9]+ frames"
  ARGS contact-phases -q --split test --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json"
       --data "$MIB_DATA/bandai-namco/dataset-2/data/dataset-2_walk_normal_010.bvh"
              "$MIB_DATA/bandai-namco/dataset-2/data/dataset-2_walk_normal_011.bvh"
       --out contact_phases_test_split)

# Errors: each exits 1 with a message that says what is wrong.
mib_add_cli_test(contact_phases_needs_profile EXIT 1 OUTPUT "--profile is required"
  ARGS contact-phases --data ${walker} --out x)
mib_add_cli_test(contact_phases_bad_split EXIT 1 OUTPUT "--split: validation not in \\{train,test,all\\}"
  ARGS contact-phases --profile ${walker_profile} --data ${walker} --out x --split validation)
mib_add_cli_test(contact_phases_missing_data EXIT 1
  OUTPUT "mib: error: .*/no-such-folder: no such file or folder"
  ARGS contact-phases --profile ${walker_profile} --data "$MIB_SOURCE_DIR/no-such-folder" --out x)
mib_add_cli_test(contact_phases_empty_split EXIT 1
  OUTPUT "mib: error: no \\.bvh files of the test split under the --data paths"
  ARGS contact-phases --split test --profile ${walker_profile} --data ${walker} --out x)
mib_add_cli_test(contact_phases_out_inside_data EXIT 1
  OUTPUT "mib: error: --out .*/tests/data/eval/phases is inside the data folder"
  ARGS contact-phases --profile ${walker_profile} --data "$MIB_SOURCE_DIR/tests/data/eval"
       --out "$MIB_SOURCE_DIR/tests/data/eval/phases")
mib_add_cli_test(contact_phases_out_beside_clip EXIT 1
  OUTPUT "mib: error: --out .*/tests/data/eval holds the clip"
  ARGS contact-phases --profile ${walker_profile} --data ${walker}
       --out "$MIB_SOURCE_DIR/tests/data/eval")
mib_add_cli_test(contact_phases_profile_does_not_fit EXIT 1
  OUTPUT "mib: error: .*walker\\.bvh: profile field .* names bone .*, which the skeleton does not have"
  ARGS contact-phases --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json" --data ${walker}
       --out contact_phases_profile_does_not_fit)
mib_add_cli_test(plot_phases_missing_file EXIT 1 OUTPUT "--phases: File does not exist"
  ARGS plot-phases --phases no-such.phases -o x.svg)
mib_add_cli_test(plot_phases_not_a_phase_file EXIT 1
  OUTPUT "mib: error: .*walker\\.bvh:1:1: "
  ARGS plot-phases --phases ${walker} -o x.svg)
mib_add_cli_test(plot_phases_bad_range EXIT 1 OUTPUT "mib: error: --to must be later than --from"
  ARGS plot-phases --phases ${steps} --from 2 --to 1 -o x.svg)
mib_add_cli_test(plot_phases_range_outside EXIT 1 OUTPUT "no frame between 10\\.000 s and 20\\.000 s"
  ARGS plot-phases --phases ${steps} --from 10 --to 20 -o x.svg)
mib_add_cli_test(contact_phases_one_clip_fails EXIT 1
  OUTPUT "mib: error: 1 of 2 clips failed \\(listed above\\)"
  ARGS contact-phases -q --profile ${walker_profile}
       --data ${walker} "$MIB_SOURCE_DIR/tests/data/bvh/malformed/truncated.bvh"
       --out contact_phases_one_clip_fails)
