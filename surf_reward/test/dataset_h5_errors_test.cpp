// The HDF5 dataset reader's errors: each damaged copy of a valid export (another format or layout version, a
// missing group, dataset or attribute, a shape that does not match, a reference out of range, a label that
// contradicts its name) is refused with a message naming the file and the object.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "bag_dataset.h"
#include "dataset_h5.h"
#include "h5_io.h"
#include "train_offline_fixture.h"

namespace surf_reward::test {
namespace {

namespace fs = std::filesystem;

class DatasetH5Errors : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    FixtureOptions o;
    o.episodes = 2;
    o.queries = 40;
    const Fixture f = make_fixture(o);
    dir_ = scratch_folder("dataset_h5_errors");
    write_bag(dir_ + "/run.bag", f);
    BagDatasetOptions read;
    read.progress = false;
    good_ = dir_ + "/good.h5";
    write_dataset_h5(read_recorded_runs({dir_ + "/run.bag"}, read), good_, {false, false, 2.0});
  }
  static void TearDownTestSuite() { fs::remove_all(fs::path(dir_).parent_path()); }

  // A copy of the good file changed by `edit` (given the file opened read-write); the reader's error.
  static std::string error_after(const std::string& name, const std::function<void(hid_t)>& edit) {
    const std::string path = dir_ + "/" + name + ".h5";
    fs::copy_file(good_, path, fs::copy_options::overwrite_existing);
    {
      h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
      EXPECT_TRUE(file.valid());
      edit(file.get());
    }
    try {
      read_dataset_h5(path);
    } catch (const std::exception& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;  // names the file first
      return message;
    }
    return "";
  }
  static h5::Node node(hid_t file, const std::string& path) {
    return h5::Node(h5::Handle(H5Oopen(file, path.c_str(), H5P_DEFAULT)), "edit", path);
  }
  static void replace_attribute(hid_t file, const std::string& object, const std::string& name, int64_t value) {
    const h5::Node n = node(file, object);
    H5Adelete(n.id(), name.c_str());
    n.attribute(name, value);
  }
  template <typename T>
  static void replace_dataset(hid_t file, const std::string& group, const std::string& name,
                              const std::vector<hsize_t>& dims) {
    H5Ldelete(file, (group + "/" + name).c_str(), H5P_DEFAULT);
    hsize_t n = 1;
    for (auto d : dims) n *= d;
    node(file, group).dataset(name, dims, std::vector<T>(n, T(0)));
  }
  static std::string dir_, good_;
};
std::string DatasetH5Errors::dir_, DatasetH5Errors::good_;

TEST_F(DatasetH5Errors, TheGoodFileReads) {
  const BagDataset data = BagDataset::from_runs(read_dataset_h5(good_));
  EXPECT_EQ(data.counts().episodes, 2);
  EXPECT_EQ(data.counts().queries, 40);
}

TEST_F(DatasetH5Errors, NotAFileOfThisFormat) {
  const std::string text = dir_ + "/text.h5";
  std::ofstream(text) << "not hdf5\n";
  try {
    read_dataset_h5(text);
    ADD_FAILURE() << "a text file was read";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("not an HDF5 file"), std::string::npos) << e.what();
  }
  const std::string e = error_after("no_format", [](hid_t f) { H5Adelete(f, "format"); });
  EXPECT_NE(e.find("not a surf-ros preference dataset"), std::string::npos) << e;
}

TEST_F(DatasetH5Errors, AnotherLayoutVersion) {
  const std::string e =
      error_after("v2", [](hid_t f) { replace_attribute(f, "/", "layout_version", kDatasetLayoutVersion + 1); });
  EXPECT_NE(e.find("layout version 2; this build reads layout version 1"), std::string::npos) << e;
  const std::string none = error_after("v_none", [](hid_t f) { H5Adelete(f, "layout_version"); });
  EXPECT_NE(none.find("missing attribute /@layout_version"), std::string::npos) << none;
}

TEST_F(DatasetH5Errors, MissingGroupsAndDatasets) {
  const std::string queries = error_after("no_queries", [](hid_t f) { H5Ldelete(f, "/queries", H5P_DEFAULT); });
  EXPECT_NE(queries.find("missing group /queries"), std::string::npos) << queries;
  const std::string episode =
      error_after("no_episode", [](hid_t f) { H5Ldelete(f, "/episodes/episode_1", H5P_DEFAULT); });
  EXPECT_NE(episode.find("holds 1 groups, total_episodes says 2"), std::string::npos) << episode;
  const std::string infos =
      error_after("no_infos", [](hid_t f) { H5Ldelete(f, "/episodes/episode_0/infos", H5P_DEFAULT); });
  EXPECT_NE(infos.find("missing group /episodes/episode_0/infos"), std::string::npos) << infos;
  const std::string choice =
      error_after("no_choice", [](hid_t f) { H5Ldelete(f, "/labels/choice", H5P_DEFAULT); });
  EXPECT_NE(choice.find("missing dataset /labels/choice"), std::string::npos) << choice;
  const std::string config =
      error_after("no_config", [](hid_t f) { H5Adelete(node(f, "/runs/run_0").id(), "config"); });
  EXPECT_NE(config.find("missing attribute /runs/run_0@config"), std::string::npos) << config;
}

TEST_F(DatasetH5Errors, MismatchedShapes) {
  const std::string actions = error_after(
      "short_actions", [](hid_t f) { replace_dataset<float>(f, "/episodes/episode_0", "actions", {999, 6}); });
  EXPECT_NE(actions.find("/episodes/episode_0/actions has shape [999, 6], expected [1000, 6]"), std::string::npos)
      << actions;
  const std::string obs = error_after("obs_without_last", [](hid_t f) {
    replace_dataset<float>(f, "/episodes/episode_1", "observations", {1000, 24});
  });
  EXPECT_NE(obs.find("observations has shape [1000, 24], expected [1001, 24]"), std::string::npos) << obs;
  const std::string width = error_after(
      "wide_obs", [](hid_t f) { replace_dataset<float>(f, "/episodes/episode_1", "observations", {1001, 17}); });
  EXPECT_NE(width.find("expected [1001, 24]"), std::string::npos) << width;
  const std::string rounds =
      error_after("short_rounds", [](hid_t f) { replace_dataset<uint32_t>(f, "/queries", "round", {39}); });
  EXPECT_NE(rounds.find("/queries/round has shape [39], expected [40]"), std::string::npos) << rounds;
  const std::string dims = error_after("dims", [](hid_t f) { replace_attribute(f, "/", "obs_dim", 17); });
  EXPECT_NE(dims.find("obs_dim / action_dim 17 / 6, but task walker-walk has 24 / 6"), std::string::npos) << dims;
  const std::string ends = error_after("early_end", [](hid_t f) {
    std::vector<uint8_t> t(1000, 0);
    t[500] = 1;
    H5Ldelete(f, "/episodes/episode_0/truncations", H5P_DEFAULT);
    node(f, "/episodes/episode_0").dataset("truncations", {1000}, t);
  });
  EXPECT_NE(ends.find("step 500 ends the episode before its last step"), std::string::npos) << ends;
}

TEST_F(DatasetH5Errors, ReferencesOutOfRange) {
  const std::string episode = error_after("bad_episode", [](hid_t f) {
    H5Ldelete(f, "/queries/first_episode", H5P_DEFAULT);
    node(f, "/queries").dataset("first_episode", {40}, std::vector<int64_t>(40, 7));
  });
  EXPECT_NE(episode.find("first_episode 7 is not an episode of the file (2)"), std::string::npos) << episode;
  const std::string start = error_after("bad_start", [](hid_t f) {
    H5Ldelete(f, "/queries/second_start", H5P_DEFAULT);
    node(f, "/queries").dataset("second_start", {40}, std::vector<uint32_t>(40, 990));
  });
  EXPECT_NE(start.find("second segment 990+60 runs past the end of its 1000-step episode"), std::string::npos)
      << start;
  const std::string label = error_after("bad_label", [](hid_t f) {
    H5Ldelete(f, "/labels/label", H5P_DEFAULT);
    node(f, "/labels").dataset("label", {38}, std::vector<int8_t>(38, 1));
  });
  EXPECT_NE(label.find("label 1 but choice 'skip' (-2)"), std::string::npos) << label;
}

}  // namespace
}  // namespace surf_reward::test
