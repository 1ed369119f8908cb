// Data folders and clip names: which names are refused before the file system is asked, which
// folder a name resolves to, that symlinks cannot lead out of a folder, and what is listed.
#include "mib/authoring/clip_roots.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mib/offline/error.h"
#include "test_support.h"

namespace mib {
namespace {

namespace fs = std::filesystem;

TEST(ClipNameProblem, AcceptsRelativeBvhNames) {
  EXPECT_EQ(clip_name_problem("walk.bvh"), "");
  EXPECT_EQ(clip_name_problem("subject1/run_normal.BVH"), "");
  EXPECT_EQ(clip_name_problem("a b/c:d.bvh"), "");
  EXPECT_EQ(clip_name_problem(".hidden.bvh"), "");
}

TEST(ClipNameProblem, RefusesNamesThatCouldLeaveTheFolder) {
  EXPECT_NE(clip_name_problem(""), "");
  EXPECT_NE(clip_name_problem("/etc/passwd.bvh").find("absolute"), std::string::npos);
  EXPECT_NE(clip_name_problem("../models/x.bvh").find("\"..\""), std::string::npos);
  EXPECT_NE(clip_name_problem("a/../../x.bvh").find("\"..\""), std::string::npos);
  EXPECT_NE(clip_name_problem("a/..").find("\"..\""), std::string::npos);
  EXPECT_NE(clip_name_problem("a\\..\\x.bvh").find("backslash"), std::string::npos);
  EXPECT_NE(clip_name_problem("a//x.bvh"), "");
  EXPECT_NE(clip_name_problem("./x.bvh"), "");
  EXPECT_NE(clip_name_problem("a/"), "");
  EXPECT_NE(clip_name_problem(std::string("a\0b.bvh", 7)).find("control"), std::string::npos);
  EXPECT_NE(clip_name_problem("a\nb.bvh").find("control"), std::string::npos);
  EXPECT_NE(clip_name_problem("notes.txt").find(".bvh"), std::string::npos);
  EXPECT_NE(clip_name_problem(std::string(2000, 'a') + ".bvh").find("longer"), std::string::npos);
}

class ClipRootsTest : public test::ScratchDirTest {
 protected:
  void write(const fs::path& path, const std::string& text = "HIERARCHY\n") {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
  }
  std::string folder(const std::string& name) { return (dir_ / name).string(); }
};

TEST_F(ClipRootsTest, RefusesMissingFoldersAndFiles) {
  write(dir_ / "file.bvh");
  EXPECT_THROW(ClipRoots({}), Error);
  try {
    ClipRoots roots({folder("nothere")});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no such data folder"), std::string::npos) << e.what();
  }
  try {
    ClipRoots roots({folder("file.bvh")});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a folder"), std::string::npos) << e.what();
  }
}

TEST_F(ClipRootsTest, ResolvesInTheFirstFolderThatHasTheClip) {
  write(dir_ / "a/both.bvh");
  write(dir_ / "b/both.bvh");
  write(dir_ / "b/sub/only_b.bvh");
  const ClipRoots roots({folder("a"), folder("b")});
  EXPECT_EQ(roots.resolve("both.bvh", "clip"), (fs::path(folder("a")) / "both.bvh").string());
  EXPECT_EQ(roots.resolve("sub/only_b.bvh", "clip"),
            (fs::path(folder("b")) / "sub/only_b.bvh").string());
  try {
    roots.resolve("missing.bvh", "keys[3].clip");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("keys[3].clip: no clip \"missing.bvh\" in the data "
                                          "folders ",
                                          0),
              0u)
        << e.what();
  }
  EXPECT_THROW(roots.resolve("../a/both.bvh", "clip"), Error);
  EXPECT_THROW(roots.resolve((fs::path(folder("a")) / "both.bvh").string(), "clip"), Error);
}

TEST_F(ClipRootsTest, SymlinksCannotLeadOutOfTheFolder) {
  write(dir_ / "outside/secret.bvh");
  write(dir_ / "root/inside.bvh");
  fs::create_symlink(dir_ / "outside/secret.bvh", dir_ / "root/link.bvh");
  fs::create_directory_symlink(dir_ / "outside", dir_ / "root/linked_dir");
  fs::create_symlink(dir_ / "root/inside.bvh", dir_ / "root/alias.bvh");
  // A folder whose name starts like the root's must not count as inside it.
  write(dir_ / "root2/near.bvh");
  fs::create_symlink(dir_ / "root2/near.bvh", dir_ / "root/near.bvh");
  const ClipRoots roots({folder("root")});
  for (const char* name : {"link.bvh", "linked_dir/secret.bvh", "near.bvh"}) {
    try {
      roots.resolve(name, "clip");
      FAIL() << name;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("is not a file inside the data folder"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(roots.resolve("alias.bvh", "clip"), (fs::path(folder("root")) / "alias.bvh").string());

  std::vector<std::string> names;
  for (const ClipRoots::Listed& entry : roots.list()) names.push_back(entry.name);
  EXPECT_EQ(names, (std::vector<std::string>{"alias.bvh", "inside.bvh"}));
}

TEST_F(ClipRootsTest, ListsBvhFilesRecursivelySortedOnceEach) {
  write(dir_ / "a/zeta.bvh", "12345");
  write(dir_ / "a/sub/alpha.BVH");
  write(dir_ / "a/notes.txt");
  write(dir_ / "a/.git/hidden.bvh");
  write(dir_ / "a/.hidden.bvh");
  write(dir_ / "b/zeta.bvh");
  write(dir_ / "b/beta.bvh");
  const ClipRoots roots({folder("a"), folder("b")});
  const std::vector<ClipRoots::Listed> listed = roots.list();
  ASSERT_EQ(listed.size(), 3u);
  EXPECT_EQ(listed[0].name, "beta.bvh");
  EXPECT_EQ(listed[0].folder, 1);
  EXPECT_EQ(listed[1].name, "sub/alpha.BVH");
  EXPECT_EQ(listed[2].name, "zeta.bvh");
  EXPECT_EQ(listed[2].folder, 0);
  EXPECT_EQ(listed[2].bytes, 5u);
  EXPECT_EQ(roots.list(2).size(), 2u);
}

TEST_F(ClipRootsTest, ResolvesAPlansClipsNamingTheField) {
  write(dir_ / "data/walk.bvh");
  const ClipRoots roots({folder("data")});
  KeysFile plan;
  plan.path = "keys.json";
  plan.start.clip = "walk.bvh";
  plan.keys.resize(3);
  plan.keys[0].pose.clip = "walk.bvh";
  plan.keys[1].pose.clip = "";  // a partial key without a pose
  plan.keys[2].pose.clip = "/abs/run.bvh";
  KeysFile relaxed = plan;
  resolve_plan_clips(roots, /*allow_absolute=*/true, &relaxed);
  const std::string walk = (fs::path(folder("data")) / "walk.bvh").string();
  EXPECT_EQ(relaxed.start.clip, walk);
  EXPECT_EQ(relaxed.keys[0].pose.clip, walk);
  EXPECT_EQ(relaxed.keys[1].pose.clip, "");
  EXPECT_EQ(relaxed.keys[2].pose.clip, "/abs/run.bvh");
  try {
    resolve_plan_clips(roots, /*allow_absolute=*/false, &plan);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("keys.json: keys[2].clip: \"/abs/run.bvh\" is an "
                                          "absolute path",
                                          0),
              0u)
        << e.what();
  }
}

}  // namespace
}  // namespace mib
