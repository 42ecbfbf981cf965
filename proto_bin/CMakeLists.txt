# The wire protocol (frames, messages, handshake, sessions) and the weight-blob codecs.
fedec_add_library(NAME fedec_proto ALIAS fedec::proto
  SOURCES byte_io.cc frame.cc frame_cipher.cc frame_decoder.cc handshake.cc key_files.cc
          message.cc message_codec.cc session.cc zlib_codec.cc
          blob_file.cc blob_format.cc blob_stream.cc byte_shuffle.cc half_float.cc tensor_codec.cc
          sha256.cc update_codec.cc upload.cc
  DEPS fedec::base fedec::tensor fedec::net ZLIB::ZLIB PkgConfig::SODIUM OpenSSL::Crypto
       tomlplusplus::tomlplusplus)
# The formats' arithmetic (int8 decode min + q * scale, the top-k residual u - q * scale)
# must give the same bits on every CPU: a robot keeps as error feedback what the server
# does not rebuild, and tests/cross_arch checks golden sets of x86-64 and aarch64 on both.
# GCC fuses a * b + c into one FMA wherever the target has it (always on aarch64, on x86-64
# with -march=native), which rounds once instead of twice: keep every product rounded.
target_compile_options(fedec_proto PRIVATE -ffp-contract=off)
