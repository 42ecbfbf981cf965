#include "proto_bin/sha256.h"

#include <gtest/gtest.h>
#include <sodium.h>

#include <random>
#include <string>
#include <utility>

#include "fmt/format.h"

namespace fedec::proto {
namespace {

std::string Hex(const Sha256& digest) {
  std::string out;
  for (uint8_t b : digest) out += fmt::format("{:02x}", b);
  return out;
}

// FIPS 180-4's examples (NIST's "SHA256.pdf" and the one-million-'a' vector).
TEST(Sha256, GivesTheFipsVectors) {
  EXPECT_EQ(Hex(Sha256Of("")),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Hex(Sha256Of("abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Hex(Sha256Of("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Hex(Sha256Of(std::string(1000000, 'a'))),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

std::string RandomBytes(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(rng());
  return s;
}

// Every length around the 64-byte block and its 55/56-byte padding boundary, and a large
// input, against libsodium's implementation (what fedec used before).
TEST(Sha256, AgreesWithLibsodiumOnEveryLengthAroundTheBlockSize) {
  ASSERT_GE(sodium_init(), 0);
  for (size_t n = 0; n <= 200; ++n) {
    const std::string data = RandomBytes(n, static_cast<uint32_t>(n));
    Sha256 expected{};
    crypto_hash_sha256(expected.data(), reinterpret_cast<const unsigned char*>(data.data()), n);
    EXPECT_EQ(Sha256Of(data), expected) << n << " bytes";
  }
  const std::string big = RandomBytes(3 << 20, 7);
  Sha256 expected{};
  crypto_hash_sha256(expected.data(), reinterpret_cast<const unsigned char*>(big.data()),
                     big.size());
  EXPECT_EQ(Sha256Of(big), expected);
}

TEST(Sha256, PiecesGiveTheDigestOfTheWhole) {
  const std::string data = RandomBytes(100000, 3);
  std::mt19937 rng(11);
  Sha256Hasher hasher;
  for (size_t at = 0; at < data.size();) {
    const size_t n = std::min<size_t>(data.size() - at, rng() % 5000);
    hasher.Update(std::string_view(data).substr(at, n));
    at += n;
  }
  EXPECT_EQ(hasher.Finish(), Sha256Of(data));
}

TEST(Sha256, FinishStartsOverAndAMovedHasherKeepsItsState) {
  Sha256Hasher hasher;
  hasher.Update("ab");
  Sha256Hasher moved = std::move(hasher);
  moved.Update("c");
  EXPECT_EQ(moved.Finish(), Sha256Of("abc"));
  moved.Update("abc");
  EXPECT_EQ(moved.Finish(), Sha256Of("abc"));
  EXPECT_EQ(moved.Finish(), Sha256Of(""));
}

}  // namespace
}  // namespace fedec::proto
