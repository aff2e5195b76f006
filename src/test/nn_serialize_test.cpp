// Checkpoint files: round trip, and a clear error for every kind of bad file.
// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen's AVX-512 kernels used below.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>

#include <unistd.h>

#include "surf/nn/mlp.h"
#include "surf/nn/serialize.h"

namespace surf::nn {
namespace {

MlpSpec spec() {
  MlpSpec s;
  s.input_dim = 5;
  s.hidden = {8, 8};
  s.output_dim = 2;
  s.hidden_activation = Activation::kLeakyRelu;
  s.output_activation = Activation::kTanh;
  s.init = Init::kTorchDefault;
  return s;
}

std::string read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}
void write_all(const std::string& path, const std::string& data) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(data.data(), static_cast<std::streamsize>(data.size()));
}

// Expects load to throw std::runtime_error whose message contains `fragment`.
void expect_load_error(const std::string& path, const std::string& fragment) {
  Rng rng(0);
  Mlp net(spec(), rng, Precision::kFp32);
  try {
    net.load(path);
    FAIL() << "no error for " << fragment;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

class SerializeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = ::testing::TempDir() + "mlp_" + std::to_string(::getpid()) + ".ckpt";
    Rng rng(11);
    Mlp net(spec(), rng, Precision::kFp32);
    net.save(path_);
    good_ = read_all(path_);
  }
  void TearDown() override { std::remove(path_.c_str()); }
  std::string path_, good_;
};

TEST_F(SerializeTest, RoundTrip) {
  Rng rng(11), other(12);
  Mlp original(spec(), rng, Precision::kFp32);
  Mlp loaded(spec(), other, Precision::kFp32);
  loaded.load(path_);
  for (size_t i = 0; i < original.parameters().size(); ++i) {
    EXPECT_EQ(loaded.parameters()[i]->value(), original.parameters()[i]->value());
  }
  Mlp fresh = Mlp::from_file(path_, Precision::kFp32);
  EXPECT_EQ(fresh.spec(), spec());
  EXPECT_EQ(fresh.parameters()[4]->value(), original.parameters()[4]->value());
}

TEST_F(SerializeTest, TruncatedFile) {
  write_all(path_, good_.substr(0, good_.size() - 7));
  expect_load_error(path_, "truncated");
  write_all(path_, good_.substr(0, 20));
  expect_load_error(path_, "truncated");
}

TEST_F(SerializeTest, CorruptByte) {
  std::string bad = good_;
  bad[bad.size() - 10] ^= 0x5a;
  write_all(path_, bad);
  expect_load_error(path_, "checksum");
}

TEST_F(SerializeTest, NotACheckpointOrMissing) {
  write_all(path_, "hello world, definitely not a checkpoint");
  expect_load_error(path_, "bad magic");
  expect_load_error(path_ + ".missing", "cannot open");
}

TEST_F(SerializeTest, ArchitectureMismatch) {
  MlpSpec other = spec();
  other.hidden = {8, 9};
  Rng rng(1);
  Mlp net(other, rng, Precision::kFp32);
  try {
    net.load(path_);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("architecture mismatch"), std::string::npos) << e.what();
  }
}

TEST_F(SerializeTest, WrongKindAndVersion) {
  BinaryWriter out;
  out.u32("x", 1);
  out.save(path_, "sac", 1);
  expect_load_error(path_, "expected 'mlp'");
  out.save(path_, "mlp", 99);
  expect_load_error(path_, "version 99");
}

}  // namespace
}  // namespace surf::nn
