#include "proto_bin/key_files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "common/base/files.h"

namespace fedec::proto {
namespace {

std::string Temp(const std::string& name) { return ::testing::TempDir() + "/" + name; }

TEST(KeyFiles, RobotKeyFileRoundTripsWithMode0600) {
  const std::string path = Temp("robot_key_test.toml");
  RobotKey key{"r-7", RandomPsk()};
  ASSERT_TRUE(WriteRobotKeyFile(path, key).ok());
  struct stat st;
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  StatusOr<RobotKey> back = ReadRobotKeyFile(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->robot_id, "r-7");
  EXPECT_EQ(back->key, key.key);
}

TEST(KeyFiles, ServerKeysLookUpRevokeAndSurviveASave) {
  const std::string path = Temp("server_keys_test.toml");
  ServerKeys keys;
  Psk a = RandomPsk(), b = RandomPsk();
  keys.Set("a", a);
  keys.Set("b.2", b);
  ASSERT_TRUE(keys.Revoke("b.2").ok());
  ASSERT_TRUE(keys.Save(path).ok());
  StatusOr<ServerKeys> back = ServerKeys::Load(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back->Lookup("a"), a);
  EXPECT_EQ(back->Lookup("b.2").status().code(), StatusCode::kPermissionDenied);
  EXPECT_EQ(back->Lookup("c").status().code(), StatusCode::kNotFound);
  EXPECT_FALSE(back->Revoke("c").ok());
}

TEST(KeyFiles, ReadableByOthersIsRefused) {
  const std::string path = Temp("loose_key_test.toml");
  ASSERT_TRUE(WriteRobotKeyFile(path, {"r1", RandomPsk()}).ok());
  ASSERT_EQ(chmod(path.c_str(), 0644), 0);
  EXPECT_EQ(ReadRobotKeyFile(path).status().code(), StatusCode::kPermissionDenied);
}

TEST(KeyFiles, MalformedKeysAreRefused) {
  const std::string path = Temp("bad_key_test.toml");
  for (std::string text : std::vector<std::string>{"robot = \"r1\"\nkey = \"abcd\"\n", "key = \"" + std::string(64, '0') + "\"\n",
                           "robot = \"bad/id\"\nkey = \"" + std::string(64, '0') + "\"\n",
                           "robot = \"r1\"\nkey = \"" + std::string(64, 'g') + "\"\n", "= broken"}) {
    ASSERT_TRUE(base::WriteFileAtomically(path, text, 0600).ok());
    EXPECT_FALSE(ReadRobotKeyFile(path).ok()) << text;
  }
  EXPECT_EQ(ReadRobotKeyFile(Temp("missing.toml")).status().code(), StatusCode::kNotFound);
}

TEST(Handshake, ProofsAndKeysDependOnEveryInput) {
  HandshakeTranscript t;
  t.robot_id = "r1";
  t.client_nonce = RandomNonce();
  t.server_nonce = RandomNonce();
  Psk k = RandomPsk();
  HandshakeTranscript other_id = t, other_nonce = t;
  other_id.robot_id = "r2";
  other_nonce.server_nonce[0] ^= 1;
  EXPECT_TRUE(ProofsEqual(ClientProof(k, t), ClientProof(k, t)));
  EXPECT_FALSE(ProofsEqual(ClientProof(k, t), ServerProof(k, t)));
  EXPECT_FALSE(ProofsEqual(ClientProof(k, t), ClientProof(k, other_id)));
  EXPECT_FALSE(ProofsEqual(ClientProof(k, t), ClientProof(k, other_nonce)));
  EXPECT_FALSE(ProofsEqual(ClientProof(k, t), ClientProof(RandomPsk(), t)));
  SessionKeys s = DeriveSessionKeys(k, t);
  EXPECT_NE(s.robot_to_server, s.server_to_robot);
  EXPECT_NE(DeriveSessionKeys(k, other_nonce).robot_to_server, s.robot_to_server);
}

}  // namespace
}  // namespace fedec::proto
