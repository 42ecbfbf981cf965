#include "proto_bin/key_files.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/base/files.h"
#include "fmt/format.h"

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

// RELIABILITY.md D8: both kinds of key file, every mode that lets the group or others
// read or write them, refused with an error that names the file and its mode.
TEST(KeyFiles, GroupOrOtherAccessIsRefusedNamingPathAndMode) {
  const std::string robot = Temp("mode_robot_key_test.toml");
  const std::string server = Temp("mode_server_keys_test.toml");
  ASSERT_TRUE(WriteRobotKeyFile(robot, {"r1", RandomPsk()}).ok());
  ServerKeys keys;
  keys.Set("r1", RandomPsk());
  ASSERT_TRUE(keys.Save(server).ok());
  for (mode_t mode : {0640, 0604, 0620, 0602, 0660, 0644, 0666, 0610, 0601}) {
    ASSERT_EQ(chmod(robot.c_str(), mode), 0);
    ASSERT_EQ(chmod(server.c_str(), mode), 0);
    const Status r = ReadRobotKeyFile(robot).status();
    const Status s = ServerKeys::Load(server).status();
    const std::string octal = fmt::format("{:04o}", mode);
    EXPECT_EQ(r.code(), StatusCode::kPermissionDenied) << octal;
    EXPECT_EQ(s.code(), StatusCode::kPermissionDenied) << octal;
    EXPECT_NE(r.message().find(robot), std::string::npos) << r;
    EXPECT_NE(r.message().find("mode " + octal), std::string::npos) << r;
    EXPECT_NE(s.message().find(server), std::string::npos) << s;
    EXPECT_NE(s.message().find("mode " + octal), std::string::npos) << s;
  }
  for (mode_t mode : {0600, 0400, 0700}) {
    ASSERT_EQ(chmod(robot.c_str(), mode), 0);
    ASSERT_EQ(chmod(server.c_str(), mode), 0);
    EXPECT_TRUE(ReadRobotKeyFile(robot).ok()) << fmt::format("{:04o}", mode);
    EXPECT_TRUE(ServerKeys::Load(server).ok()) << fmt::format("{:04o}", mode);
  }
}

// Written 0600 whatever the umask (the mode is set on the descriptor, not left to it).
TEST(KeyFiles, WrittenMode0600EvenWithAPermissiveUmask) {
  const mode_t old = umask(0);
  const std::string robot = Temp("umask_robot_key_test.toml");
  const std::string server = Temp("umask_server_keys_test.toml");
  const bool wrote = WriteRobotKeyFile(robot, {"r1", RandomPsk()}).ok() && ServerKeys().Save(server).ok();
  umask(old);
  ASSERT_TRUE(wrote);
  for (const std::string& path : {robot, server}) {
    struct stat st;
    ASSERT_EQ(stat(path.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0600u) << path;
    EXPECT_EQ(st.st_uid, geteuid()) << path;
  }
}

// Owned by another (unprivileged) user: refused even at mode 0600, naming the owner.
// Needs root, to chown the file away from the user running the test.
TEST(KeyFiles, OwnedByAnotherUserIsRefused) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to chown a file to another user";
  const std::string path = Temp("owner_key_test.toml");
  ASSERT_TRUE(WriteRobotKeyFile(path, {"r1", RandomPsk()}).ok());
  ASSERT_EQ(chown(path.c_str(), 4321, 4321), 0);
  const Status s = ReadRobotKeyFile(path).status();
  EXPECT_EQ(s.code(), StatusCode::kPermissionDenied) << s;
  EXPECT_NE(s.message().find("owned by uid 4321"), std::string::npos) << s;
  ASSERT_EQ(chown(path.c_str(), 0, 0), 0);
  EXPECT_TRUE(ReadRobotKeyFile(path).ok());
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
