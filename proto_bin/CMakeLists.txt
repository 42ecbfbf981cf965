# The wire protocol (frames, messages, weight-blob codecs). Its sources arrive with the
# protocol work; until then fedec::proto only carries its dependencies.
add_library(fedec_proto INTERFACE)
target_link_libraries(fedec_proto INTERFACE fedec::common ZLIB::ZLIB PkgConfig::SODIUM)
add_library(fedec::proto ALIAS fedec_proto)
