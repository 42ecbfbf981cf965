// The upload child of C1: `fedec_reliability upload-child KEY_FILE PORT ROUND BLOB_FILE
// CHUNK_BYTES RATE_BITS_PER_S` uploads one blob through proto::SendUpload (the robot's
// real upload path) and prints "acked <durable_bytes>" after every ACK, flushed, so that
// the parent knows exactly what was acknowledged when it SIGKILLs this process; at the
// end "done resumed=<bytes> sent=<bytes>".
#include <cstdio>
#include <cstdlib>

#include "common/base/files.h"
#include "proto_bin/key_files.h"
#include "proto_bin/upload.h"
#include "tests/reliability/suites.h"
#include "tests/reliability/workload.h"

namespace fedec::reliability {

int RunUploadChild(int argc, char** argv) {
  if (argc != 8) {
    std::fprintf(stderr, "usage: upload-child KEY_FILE PORT ROUND BLOB CHUNK RATE\n");
    return 2;
  }
  StatusOr<proto::RobotKey> key = proto::ReadRobotKeyFile(argv[2]);
  StatusOr<std::string> blob = base::ReadFile(argv[5]);
  if (!key.ok() || !blob.ok()) {
    std::fprintf(stderr, "upload-child: %s %s\n", key.status().ToString().c_str(),
                 blob.status().ToString().c_str());
    return 2;
  }
  proto::SessionOptions options;
  options.send_rate_bits_per_s = std::atof(argv[7]);
  const base::HostPort server{"127.0.0.1", static_cast<uint16_t>(std::atoi(argv[3]))};
  StatusOr<proto::ClientSession> session =
      proto::ClientSession::Connect(server, key->robot_id, key->key, options);
  if (!session.ok()) {
    std::printf("error %s\n", session.status().ToString().c_str());
    return 1;
  }
  proto::UploadBegin begin = proto::MakeUploadBegin(
      std::strtoull(argv[4], nullptr, 10), key->robot_id, 100, TestEmbedding(0), *blob,
      static_cast<uint32_t>(std::atoi(argv[6])));
  StatusOr<proto::UploadResult> result =
      proto::SendUpload(*session, begin, *blob, [](uint64_t durable, uint64_t) {
        std::printf("acked %llu\n", static_cast<unsigned long long>(durable));
        std::fflush(stdout);
      });
  if (!result.ok()) {
    std::printf("error %s\n", result.status().ToString().c_str());
    return 1;
  }
  std::printf("done resumed=%llu sent=%llu\n",
              static_cast<unsigned long long>(result->resumed_from_bytes),
              static_cast<unsigned long long>(result->sent_bytes));
  return 0;
}

}  // namespace fedec::reliability
