# `mib inspect`: counts on the three data-root skeletons, the derived profiles, error handling.
# Keep "[" and "]" balanced within each OUTPUT regex: CMake does not split lists inside brackets.

# Data root (skipped without it).
mib_add_cli_test(inspect_bandai_json EXIT 0
  OUTPUT "\"joints\":22,.*\"frames\":195,\"fps\":30\\.0,.*\"units\":\"cm\""
  ARGS inspect --json "$MIB_DATA/bandai-namco/dataset-1/data/dataset-1_walk_normal_001.bvh")
mib_add_cli_test(inspect_bandai_contacts EXIT 0
  OUTPUT "\"root_bone\":\"Hips\",.*\"contacts\":\\[\"Hips\",\"Hand_L\",\"Hand_R\",\"Foot_L\",\"Foot_R\"\\]"
  ARGS inspect --json "$MIB_DATA/bandai-namco/dataset-1/data/dataset-1_walk_normal_001.bvh")
mib_add_cli_test(inspect_lafan1_json EXIT 0
  OUTPUT "\"joints\":22,.*\"frames\":4918,\"fps\":30\\.0,.*\"facing\":\\{\"method\":\"hips_and_shoulders\",\"left_hip\":\"LeftUpLeg\",\"right_hip\":\"RightUpLeg\",\"left_shoulder\":\"LeftArm\",\"right_shoulder\":\"RightArm\"\\}"
  ARGS inspect --json "$MIB_DATA/lafan1/full/walk4_subject1.bvh")
mib_add_cli_test(inspect_mann_dog_json EXIT 0
  OUTPUT "\"joints\":21,.*\"frames\":1531,\"fps\":60\\.0,.*\"facing\":\\{\"method\":\"neck_hips\",\"neck\":\"Neck\"\\},\"contacts\":\\[\"LeftHand\",\"RightHand\",\"LeftFoot\",\"RightFoot\"\\]"
  ARGS inspect --json "$MIB_DATA/mann-dog/D1_001_KAN01_001.bvh")
mib_add_cli_test(inspect_mann_dog_with_shipped_profile EXIT 0
  OUTPUT "\"profile_source\":\"derived \\+ .*profiles/mann-dog\\.json\",\"profile\":\\{\"name\":\"mann-dog\""
  ARGS inspect --json --profile "$MIB_SOURCE_DIR/profiles/mann-dog.json"
       "$MIB_DATA/mann-dog/D1_001_KAN01_001.bvh")
mib_add_cli_test(inspect_lafan1_text EXIT 0
  OUTPUT "joints: 22   frames: 4918   fps: 30   duration: 163\\.932 s   units: cm"
  ARGS inspect "$MIB_DATA/lafan1/full/walk4_subject1.bvh")

# Committed fixtures.
mib_add_cli_test(inspect_text_tree EXIT 0
  OUTPUT "^ {16}lHand  \\(end site\\)$"
  ARGS inspect "$MIB_SOURCE_DIR/tests/data/bvh/profile_daz_biped.bvh")
mib_add_cli_test(inspect_text_summary EXIT 0
  OUTPUT "joints: 21   frames: 3   fps: 30   duration: 0\\.100 s   units: cm"
  ARGS inspect "$MIB_SOURCE_DIR/tests/data/bvh/profile_daz_biped.bvh")
mib_add_cli_test(inspect_text_profile EXIT 0
  OUTPUT "contacts: hip, lHand, rHand, lFoot, rFoot   \\[height <= 0\\.15 m, speed <= 1 m/s\\]"
  ARGS inspect "$MIB_SOURCE_DIR/tests/data/bvh/profile_daz_biped.bvh")
mib_add_cli_test(inspect_json_quadruped EXIT 0
  OUTPUT "\"mirror_pairs\":..\"front0_L\",\"front0_R\".,.*\"root_bone\":\"root\",\"facing\":\\{\"method\":\"neck_hips\",\"neck\":\"cervical\"\\}"
  ARGS inspect --json "$MIB_SOURCE_DIR/tests/data/bvh/profile_quadruped.bvh")
mib_add_cli_test(inspect_profile_override EXIT 0
  OUTPUT "\"contacts\":\\[\"lFoot\",\"rFoot\"\\],\"profile_source\":\"derived \\+ "
  ARGS inspect --json --profile "$MIB_SOURCE_DIR/tests/data/bvh/profile_override.json"
       "$MIB_SOURCE_DIR/tests/data/bvh/profile_daz_biped.bvh")
mib_add_cli_test(inspect_profile_does_not_fit EXIT 1
  OUTPUT "^mib: error: .*profile_daz_biped\\.bvh: profile .*lafan1\\.json does not fit this skeleton: \"root_bone\": no joint named \"Hips\" in the skeleton \\(did you mean \"hip\"\\?\\)$"
  ARGS inspect --profile "$MIB_SOURCE_DIR/profiles/lafan1.json"
       "$MIB_SOURCE_DIR/tests/data/bvh/profile_daz_biped.bvh")
mib_add_cli_test(inspect_profile_syntax_error EXIT 1
  OUTPUT "^mib: error: .*profile_bad_override\\.json:3:22: invalid JSON: "
  ARGS inspect --profile "$MIB_SOURCE_DIR/tests/data/bvh/profile_bad_override.json"
       "$MIB_SOURCE_DIR/tests/data/bvh/profile_daz_biped.bvh")

# Errors.
mib_add_cli_test(inspect_missing_file EXIT 1
  OUTPUT "^mib: error: .*no_such_file\\.bvh"
  ARGS inspect no_such_file.bvh)
mib_add_cli_test(inspect_malformed_file EXIT 1
  OUTPUT "^mib: error: .*tests/data/bvh/profile_malformed\\.bvh:4:15: "
  ARGS inspect "$MIB_SOURCE_DIR/tests/data/bvh/profile_malformed.bvh")
mib_add_cli_test(inspect_no_arguments EXIT 1
  OUTPUT "files is required"
  ARGS inspect)
mib_add_cli_test(inspect_help EXIT 0
  OUTPUT "mib inspect --json data/\\*\\.bvh"
  ARGS inspect --help)
# Several files, one bad: the others are still inspected, each error is reported, exit status 1.
mib_add_cli_test(inspect_several_files_summary EXIT 1
  OUTPUT "^mib: error: 2 of 4 files could not be inspected$"
  ARGS inspect --json "$MIB_SOURCE_DIR/tests/data/bvh/profile_daz_biped.bvh" no_such_file.bvh
       "$MIB_SOURCE_DIR/tests/data/bvh/profile_malformed.bvh"
       "$MIB_SOURCE_DIR/tests/data/bvh/profile_quadruped.bvh")
mib_add_cli_test(inspect_several_files_continue EXIT 1
  OUTPUT "^\\{\"file\":\".*profile_quadruped\\.bvh\",\"joints\":21,"
  ARGS inspect --json "$MIB_SOURCE_DIR/tests/data/bvh/profile_daz_biped.bvh" no_such_file.bvh
       "$MIB_SOURCE_DIR/tests/data/bvh/profile_quadruped.bvh")
mib_add_cli_test(inspect_several_files_error_object EXIT 1
  OUTPUT "^\\{\"file\":\"no_such_file\\.bvh\",\"error\":\""
  ARGS inspect --json "$MIB_SOURCE_DIR/tests/data/bvh/profile_daz_biped.bvh" no_such_file.bvh)
# A skeleton that cannot be profiled is still inspected (exit 0), with the reason and a way out.
mib_add_cli_test(inspect_underivable_text EXIT 0
  OUTPUT "^  profile: not derived: cannot derive a skeleton profile: no hips joint .* pass it with --profile$"
  ARGS inspect "$MIB_SOURCE_DIR/tests/data/bvh/profile_unnamed.bvh")
mib_add_cli_test(inspect_underivable_json EXIT 0
  OUTPUT "\"root_bone\":null,\"facing\":null,\"contacts\":.{2},\"profile_error\":\"cannot derive a skeleton profile: "
  ARGS inspect --json "$MIB_SOURCE_DIR/tests/data/bvh/profile_unnamed.bvh")
# A --profile that does not fit is an error naming its problem and why derivation failed.
mib_add_cli_test(inspect_underivable_with_full_profile EXIT 1
  OUTPUT "profile_unnamed\\.bvh: profile .*lafan1\\.json does not fit this skeleton: \"root_bone\": no joint named \"Hips\" in the skeleton \\(cannot derive"
  ARGS inspect --profile "$MIB_SOURCE_DIR/profiles/lafan1.json"
       "$MIB_SOURCE_DIR/tests/data/bvh/profile_unnamed.bvh")
