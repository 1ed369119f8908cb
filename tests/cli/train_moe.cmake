# `mib train` and `mib bench-train`: a tiny training of the in-betweening network on a dataset
# prepared from the example clips (with the synthetic phase files), resuming, and the user errors
# (exit 1 with a message). Outputs land in the CLI tests' working directory.
if(NOT MIB_BUILD_TRAINING)
  return()
endif()
set(moe_small "$MIB_SOURCE_DIR/tests/data/train/small_moe.json")
set(moe_tiny --config ${moe_small} --threads 1 --quiet)

mib_add_cli_test(train_help EXIT 0 OUTPUT "Examples:" ARGS train --help)
mib_add_cli_test(bench_train_help EXIT 0 OUTPUT "Examples:" ARGS bench-train --help)

# The dataset, the training, then resuming (in this order: each step reads what the one before
# wrote).
mib_add_cli_test(train_moe_prepare EXIT 0 OUTPUT "^wrote cli_moe\\.mibdata: 354 samples"
  ARGS prepare -q --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json"
       --data "$MIB_SOURCE_DIR/examples" --split all
       --phases "$MIB_SOURCE_DIR/tests/data/prepare/phases" --out cli_moe.mibdata)
mib_add_cli_test(train_moe_examples EXIT 0
  OUTPUT "mib: epoch 2/2: train loss [0-9.]+, validation loss [0-9.]+, lr [0-9.e-]+, [0-9.]+ s \\([0-9]+ samples/s\\); saved cli_moe\\.mib\nmib: trained 2 epochs; model cli_moe\\.mib, log cli_moe\\.mib\\.log$"
  ARGS train --dataset cli_moe.mibdata --out cli_moe.mib --epochs 2 --force ${moe_tiny})
mib_add_cli_test(train_moe_resume_when_finished EXIT 0
  OUTPUT "cli_moe\\.mib has already trained 2 of 2 epochs"
  ARGS train --dataset cli_moe.mibdata --out cli_moe.mib --resume)
mib_add_cli_test(train_moe_resume_more_epochs EXIT 0
  OUTPUT "mib: epoch 3/3: train loss [0-9.]+, validation loss [0-9.]+, .*saved cli_moe\\.mib"
  ARGS train --dataset cli_moe.mibdata --out cli_moe.mib --resume --epochs 3 --threads 1 -q)
# The log's last line: epoch, train loss, validation loss, seconds, samples/s, learning rate.
add_test(NAME cli_train_moe_log
         COMMAND bash -c "tail -n 1 cli_moe.mib.log | grep -Eq '^3 [0-9.]+ [0-9.]+ [0-9.]+ [0-9]+ [0-9.e-]+$'"
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli_train_moe_log PROPERTIES LABELS cli)
mib_add_cli_test(train_moe_refuses_to_overwrite EXIT 1
  OUTPUT "cli_moe\\.mib exists: pass --resume to continue its training, or --force"
  ARGS train --dataset cli_moe.mibdata --out cli_moe.mib ${moe_tiny})
mib_add_cli_test(train_moe_resume_other_seed EXIT 1
  OUTPUT "--seed differs from the run saved in cli_moe\\.mib\\.ckpt"
  ARGS train --dataset cli_moe.mibdata --out cli_moe.mib --resume --seed 5)
mib_add_cli_test(train_moe_resume_other_data EXIT 1 OUTPUT "was trained on other data"
  ARGS train --dataset cli_moe_other.mibdata --out cli_moe.mib --resume)
mib_add_cli_test(train_moe_prepare_other EXIT 0 OUTPUT "^wrote cli_moe_other\\.mibdata"
  ARGS prepare -q --profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json"
       --data "$MIB_SOURCE_DIR/examples" --split all --phases none --out cli_moe_other.mibdata)
set_tests_properties(cli_train_moe_prepare PROPERTIES FIXTURES_SETUP moe_data)
set_tests_properties(cli_train_moe_prepare_other PROPERTIES FIXTURES_SETUP moe_other_data)
set_tests_properties(cli_train_moe_examples PROPERTIES
                     FIXTURES_REQUIRED moe_data FIXTURES_SETUP moe_trained)
set_tests_properties(cli_train_moe_resume_when_finished PROPERTIES
                     FIXTURES_REQUIRED "moe_data;moe_trained" FIXTURES_SETUP moe_checked)
set_tests_properties(cli_train_moe_resume_more_epochs PROPERTIES
                     FIXTURES_REQUIRED "moe_data;moe_trained;moe_checked" FIXTURES_SETUP moe_extended)
set_tests_properties(cli_train_moe_log cli_train_moe_refuses_to_overwrite
                     cli_train_moe_resume_other_seed
                     PROPERTIES FIXTURES_REQUIRED "moe_data;moe_trained;moe_extended")
set_tests_properties(cli_train_moe_resume_other_data PROPERTIES
                     FIXTURES_REQUIRED "moe_trained;moe_extended;moe_other_data")

# User errors.
mib_add_cli_test(train_moe_missing_dataset EXIT 1
  OUTPUT "^mib: error: no_such\\.mibdata: no such dataset file \\(make one with mib prepare\\)$"
  ARGS train --dataset no_such.mibdata --out cli_moe_x.mib)
mib_add_cli_test(train_moe_not_a_dataset EXIT 1 OUTPUT "walk_normal\\.bvh"
  ARGS train --dataset "$MIB_SOURCE_DIR/examples/walk_normal.bvh" --out cli_moe_x.mib)
mib_add_cli_test(train_moe_bad_config_key EXIT 1
  OUTPUT "bad_key\\.json: unknown key \"hiden\" \\(known keys: experts, hidden, "
  ARGS train --dataset no_such.mibdata --out cli_moe_x.mib
       --config "$MIB_SOURCE_DIR/tests/data/train/bad_key.json")
mib_add_cli_test(train_moe_resume_nothing EXIT 1
  OUTPUT "--resume: cli_moe_x\\.mib\\.ckpt does not exist"
  ARGS train --dataset cli_moe.mibdata --out cli_moe_x.mib --resume)
mib_add_cli_test(train_moe_out_folder_missing EXIT 1 OUTPUT "the folder no_dir does not exist"
  ARGS train --dataset cli_moe.mibdata --out no_dir/x.mib)
mib_add_cli_test(train_moe_bad_precision EXIT 1 OUTPUT "--precision"
  ARGS train --dataset cli_moe.mibdata --out cli_moe_x.mib --precision float8)
mib_add_cli_test(bench_train_no_python EXIT 1
  OUTPUT "no_such_python cannot import torch .*install Debian's python3-torch"
  ARGS bench-train --python no_such_python --seconds 1)
mib_add_cli_test(bench_train_cpp_only EXIT 0 OUTPUT "^samples_per_s [0-9]+ "
  ARGS bench-train --no-python --seconds 1 --batch 32 --threads 1 --experts 2 --hidden 64)
