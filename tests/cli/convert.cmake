# `mib convert`: exit codes and messages. Outputs land in the CLI tests' working directory.
set(convert_small "$MIB_SOURCE_DIR/tests/data/bvh/convert_small.bvh")
set(convert_fbx "$MIB_SOURCE_DIR/tests/data/fbx/convert_small.fbx")

mib_add_cli_test(convert_help EXIT 0 OUTPUT "Examples:" ARGS convert --help)

# Success: every supported direction, writing the file.
mib_add_cli_test(convert_bvh_to_bvh_60fps EXIT 0 OUTPUT "wrote convert_60fps.bvh: [0-9]+ frames at 60 fps"
                 ARGS convert ${convert_small} -o convert_60fps.bvh --fps 60)
mib_add_cli_test(convert_bvh_to_glb EXIT 0 OUTPUT "wrote convert_small.glb: 5 frames"
                 ARGS convert ${convert_small} -o convert_small.glb)
mib_add_cli_test(convert_glb_to_bvh EXIT 0 OUTPUT "wrote convert_from_glb.bvh: 5 frames at 30 fps, 7 joints"
                 ARGS convert convert_small.glb -o convert_from_glb.bvh)
mib_add_cli_test(convert_fbx_to_bvh EXIT 0 OUTPUT "wrote convert_from_fbx.bvh: 5 frames at 30 fps, 7 joints"
                 ARGS convert ${convert_fbx} -o convert_from_fbx.bvh)
mib_add_cli_test(convert_fbx_to_glb_24fps EXIT 0 OUTPUT "wrote convert_from_fbx.glb: 4 frames at 24 fps"
                 ARGS convert ${convert_fbx} -o convert_from_fbx.glb --fps 24)
mib_add_cli_test(convert_scale_and_mirror EXIT 0 OUTPUT "wrote convert_mirrored.bvh"
                 ARGS convert ${convert_small} -o convert_mirrored.bvh --scale 0.01 --mirror)
mib_add_cli_test(convert_mirror_with_profile EXIT 0 OUTPUT "wrote convert_mirrored_profile.glb"
                 ARGS convert ${convert_small} -o convert_mirrored_profile.glb --mirror
                      --profile $MIB_SOURCE_DIR/tests/data/convert_small_profile.json)
mib_add_cli_test(convert_lafan1_to_glb EXIT 0 OUTPUT "wrote convert_lafan1.glb: [0-9]+ frames"
                 ARGS convert $MIB_DATA/lafan1/full/dance1_subject1.bvh -o convert_lafan1.glb)
# The GLB and the same-path checks read files that earlier tests write.
set_tests_properties(cli_convert_bvh_to_glb cli_convert_bvh_to_bvh_60fps
                     PROPERTIES FIXTURES_SETUP convert_outputs)
set_tests_properties(cli_convert_glb_to_bvh PROPERTIES FIXTURES_REQUIRED convert_outputs)

# User errors: exit 1 with a message saying what is wrong.
mib_add_cli_test(convert_unknown_output_extension EXIT 1 OUTPUT "unknown output extension '.txt'"
                 ARGS convert ${convert_small} -o convert_out.txt)
mib_add_cli_test(convert_unknown_input_extension EXIT 1 OUTPUT "unknown input extension '.c3d'"
                 ARGS convert convert_in.c3d -o convert_out.bvh)
mib_add_cli_test(convert_missing_input EXIT 1 OUTPUT "convert_missing.bvh: no such file"
                 ARGS convert convert_missing.bvh -o convert_out.bvh)
mib_add_cli_test(convert_fps_zero EXIT 1 OUTPUT "--fps must be a positive, finite number, got 0"
                 ARGS convert ${convert_small} -o convert_out.bvh --fps 0)
mib_add_cli_test(convert_scale_negative EXIT 1 OUTPUT "--scale must be a positive, finite number"
                 ARGS convert ${convert_small} -o convert_out.bvh --scale -2)
mib_add_cli_test(convert_scale_not_finite EXIT 1 OUTPUT "--scale must be a positive, finite number"
                 ARGS convert ${convert_small} -o convert_out.bvh --scale inf)
mib_add_cli_test(convert_fps_not_a_number EXIT 1 OUTPUT "fps"
                 ARGS convert ${convert_small} -o convert_out.bvh --fps fast)
mib_add_cli_test(convert_missing_profile EXIT 1 OUTPUT "convert_missing_profile.json"
                 ARGS convert ${convert_small} -o convert_out.bvh --profile convert_missing_profile.json)
mib_add_cli_test(convert_missing_output_option EXIT 1 OUTPUT "output"
                 ARGS convert ${convert_small})
# Same file under another spelling (./), written by convert_bvh_to_bvh_60fps: refused, untouched.
mib_add_cli_test(convert_same_path_refused EXIT 1 OUTPUT "refusing to overwrite the input file"
                 ARGS convert convert_60fps.bvh -o ./convert_60fps.bvh)
set_tests_properties(cli_convert_same_path_refused PROPERTIES FIXTURES_REQUIRED convert_outputs)
