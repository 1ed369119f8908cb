# `mib train-phases` and `mib phases`: a tiny end-to-end training on the example clips (60 frames
# each, so 1 s windows), resuming, phase extraction, and the user errors (exit 1 with a message).
# Outputs land in the CLI tests' working directory.
if(NOT MIB_BUILD_TRAINING)
  return()
endif()
set(examples "$MIB_SOURCE_DIR/examples")
set(bandai_profile "$MIB_SOURCE_DIR/profiles/bandai-namco.json")
set(tiny_training --window 1 --channels 2 --max-windows 64 --threads 1 --quiet)

mib_add_cli_test(train_phases_help EXIT 0 OUTPUT "Examples:" ARGS train-phases --help)
mib_add_cli_test(phases_help EXIT 0 OUTPUT "Examples:" ARGS phases --help)

# Training, then resuming (in this order: each step reads what the one before wrote).
mib_add_cli_test(train_phases_examples EXIT 0
  OUTPUT "^mib: trained 2 epochs; model cli_pae\\.pt, log cli_pae\\.pt\\.log$"
  ARGS train-phases --profile ${bandai_profile} --data ${examples} --out cli_pae.pt --epochs 2
       --force ${tiny_training})
mib_add_cli_test(train_phases_resume_when_finished EXIT 0
  OUTPUT "cli_pae\\.pt has already trained 2 of 2 epochs"
  ARGS train-phases --data ${examples} --out cli_pae.pt --resume)
mib_add_cli_test(train_phases_resume_more_epochs EXIT 0
  OUTPUT "^mib: epoch 3/3: loss [0-9.]+, lr [0-9.e-]+, [0-9.]+ s \\([0-9]+ windows/s\\); saved cli_pae\\.pt$"
  ARGS train-phases --data ${examples} --out cli_pae.pt --resume --epochs 3 --threads 1)
mib_add_cli_test(train_phases_resume_other_options EXIT 1
  OUTPUT "--channels differs from the checkpoint's cli_pae\\.pt"
  ARGS train-phases --data ${examples} --out cli_pae.pt --resume --channels 4)
mib_add_cli_test(train_phases_resume_other_data EXIT 1
  OUTPUT "the training data differ from those of the epochs already done"
  ARGS train-phases --data ${examples}/walk_normal.bvh --out cli_pae.pt --resume --epochs 9
       --threads 1)
mib_add_cli_test(train_phases_refuses_to_overwrite EXIT 1
  OUTPUT "cli_pae\\.pt exists: pass --resume to continue its training, or --force"
  ARGS train-phases --profile ${bandai_profile} --data ${examples} --out cli_pae.pt)
mib_add_cli_test(phases_examples EXIT 0
  OUTPUT "wrote 6 phase files \\(3 clips and their mirrors\\) into cli_phases"
  ARGS phases --model cli_pae.pt --data ${examples} --out cli_phases --threads 1 --quiet)
mib_add_cli_test(phases_bandai_walk EXIT 0
  OUTPUT "wrote 2 phase files \\(1 clips and their mirrors\\)"
  ARGS phases --model cli_pae.pt --out cli_phases_walk --threads 1 --quiet
       --data "$MIB_DATA/bandai-namco/dataset-1/data/dataset-1_walk_normal_001.bvh")
mib_add_cli_test(phases_other_skeleton EXIT 1
  OUTPUT "the profile cli_pae\\.pt \\(its recorded profile\\) does not fit"
  ARGS phases --model cli_pae.pt --data $MIB_SOURCE_DIR/tests/data/bvh/simple.bvh --out cli_phases)
set_tests_properties(cli_train_phases_examples PROPERTIES FIXTURES_SETUP pae_trained)
set_tests_properties(cli_train_phases_resume_when_finished PROPERTIES
                     FIXTURES_REQUIRED pae_trained FIXTURES_SETUP pae_checked)
set_tests_properties(cli_train_phases_resume_more_epochs PROPERTIES
                     FIXTURES_REQUIRED "pae_trained;pae_checked" FIXTURES_SETUP pae_extended)
set_tests_properties(cli_train_phases_resume_other_options cli_train_phases_resume_other_data
                     cli_train_phases_refuses_to_overwrite cli_phases_examples
                     cli_phases_bandai_walk cli_phases_other_skeleton
                     PROPERTIES FIXTURES_REQUIRED "pae_trained;pae_extended")

# User errors.
mib_add_cli_test(train_phases_missing_data EXIT 1 OUTPUT "no_such_dir: no such file or folder"
  ARGS train-phases --profile ${bandai_profile} --data no_such_dir --out x.pt)
mib_add_cli_test(train_phases_no_bvh_files EXIT 1 OUTPUT "no \\.bvh files found"
  ARGS train-phases --profile ${bandai_profile} --data $MIB_SOURCE_DIR/tests/data/fbx --out x.pt)
mib_add_cli_test(train_phases_empty_split EXIT 1
  OUTPUT "none of the 3 BVH files under --data is in the test split"
  ARGS train-phases --profile ${bandai_profile} --data ${examples} --split test --out x.pt)
mib_add_cli_test(train_phases_profile_does_not_fit EXIT 1
  OUTPUT "the profile .*lafan1\\.json does not fit .*examples/run_normal\\.bvh"
  ARGS train-phases --profile $MIB_SOURCE_DIR/profiles/lafan1.json --data ${examples} --out x.pt)
mib_add_cli_test(train_phases_clips_too_short EXIT 1
  OUTPUT "every clip is shorter than one window \\(61 frames, 2 s\\)"
  ARGS train-phases --profile ${bandai_profile} --data ${examples} --out x.pt --threads 1)
mib_add_cli_test(train_phases_needs_profile EXIT 1 OUTPUT "--profile is required"
  ARGS train-phases --data ${examples} --out x.pt)
mib_add_cli_test(train_phases_resume_nothing EXIT 1 OUTPUT "--resume: x\\.pt does not exist"
  ARGS train-phases --data ${examples} --out x.pt --resume)
mib_add_cli_test(train_phases_bad_option EXIT 1 OUTPUT "invalid training options|batch size"
  ARGS train-phases --profile ${bandai_profile} --data ${examples} --out x.pt --batch 1)
mib_add_cli_test(train_phases_out_folder_missing EXIT 1 OUTPUT "the folder no_dir does not exist"
  ARGS train-phases --profile ${bandai_profile} --data ${examples} --out no_dir/x.pt)
mib_add_cli_test(phases_not_a_checkpoint EXIT 1
  OUTPUT "walk_normal\\.bvh: not a PAE checkpoint"
  ARGS phases --model ${examples}/walk_normal.bvh --data ${examples} --out cli_phases_x)
mib_add_cli_test(phases_missing_model EXIT 1 OUTPUT "no_model\\.pt: no such model file"
  ARGS phases --model no_model.pt --data ${examples} --out cli_phases_x)
