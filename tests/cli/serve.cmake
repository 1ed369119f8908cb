# `mib serve` arguments that must be refused before it listens (exit 1 with a message naming the
# problem), and keys files saved by the tool run through `mib generate --data`. The server itself
# is tested in tests/server (its API and HTTP) and tests/browser (the page).
set(model "$MIB_SOURCE_DIR/models/bandai-namco.mib")
set(examples "$MIB_SOURCE_DIR/examples")
set(saved "$MIB_SOURCE_DIR/tests/data/serve")

mib_add_cli_test(serve_help EXIT 0 OUTPUT "mib serve --model models/bandai-namco.mib --data examples"
  ARGS serve --help)
mib_add_cli_test(serve_missing_model EXIT 1 OUTPUT "--model is required" ARGS serve --data ${examples})
mib_add_cli_test(serve_missing_data EXIT 1 OUTPUT "--data is required" ARGS serve --model ${model})
mib_add_cli_test(serve_model_not_found EXIT 1 OUTPUT "nothere\\.mib"
  ARGS serve --model nothere.mib --data ${examples})
mib_add_cli_test(serve_data_not_found EXIT 1 OUTPUT "mib: error: nothere: no such data folder"
  ARGS serve --model ${model} --data ${examples} --data nothere)
mib_add_cli_test(serve_data_is_a_file EXIT 1 OUTPUT "walk_normal\\.bvh: not a folder"
  ARGS serve --model ${model} --data ${examples}/walk_normal.bvh)
mib_add_cli_test(serve_port_out_of_range EXIT 1 OUTPUT "--port: Value 70000 not in range"
  ARGS serve --model ${model} --data ${examples} --port 70000)
mib_add_cli_test(serve_port_not_a_number EXIT 1 OUTPUT "--port"
  ARGS serve --model ${model} --data ${examples} --port http)
mib_add_cli_test(serve_bad_host EXIT 1 OUTPUT "cannot listen on 256\\.1\\.2\\.3:0"
  ARGS serve --model ${model} --data ${examples} --host 256.1.2.3 --port 0)

# A keys file as the tool saves it: clip names relative to the data folder, which --data gives.
mib_add_cli_test(serve_saved_keys_run_in_generate EXIT 0
  OUTPUT "wrote serve_saved\\.bvh: 71 frames at 30 fps \\(10 context, 60 generated\\), 1 keys"
  ARGS generate --model ${model} --keys ${saved}/saved_keys.json --data ${examples}
       -o serve_saved.bvh)
mib_add_cli_test(serve_saved_keys_need_data EXIT 1 OUTPUT "start: .*serve/walk_normal\\.bvh: no such file"
  ARGS generate --model ${model} --keys ${saved}/saved_keys.json -o serve_saved_bad.bvh)
mib_add_cli_test(serve_saved_keys_stay_in_data EXIT 1
  OUTPUT "escaping_keys\\.json: start\\.clip: \"\\.\\./examples/walk_normal\\.bvh\" contains \"\\.\\.\""
  ARGS generate --model ${model} --keys ${saved}/escaping_keys.json --data ${examples}
       -o serve_saved_bad.bvh)
mib_add_cli_test(serve_data_with_from_to EXIT 0 OUTPUT "wrote serve_from_to\\.bvh: 31 frames"
  ARGS generate --model ${model} --from walk_normal.bvh:45 --to run_normal.bvh:30 --frames 20
       --data ${examples} -o serve_from_to.bvh)
mib_add_cli_test(serve_data_missing_clip EXIT 1
  OUTPUT "--to: no clip \"nothere\\.bvh\" in the data folder "
  ARGS generate --model ${model} --from walk_normal.bvh:45 --to nothere.bvh:30 --frames 20
       --data ${examples} -o serve_saved_bad.bvh)
