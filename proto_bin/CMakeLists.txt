# The wire protocol (frames, messages, handshake, sessions) and the weight-blob codecs.
fedec_add_library(NAME fedec_proto ALIAS fedec::proto
  SOURCES byte_io.cc frame.cc frame_cipher.cc frame_decoder.cc handshake.cc key_files.cc
          message.cc message_codec.cc session.cc zlib_codec.cc
          blob_file.cc blob_format.cc blob_stream.cc byte_shuffle.cc half_float.cc tensor_codec.cc
          update_codec.cc upload.cc
  DEPS fedec::base fedec::tensor fedec::net ZLIB::ZLIB PkgConfig::SODIUM
       tomlplusplus::tomlplusplus)
