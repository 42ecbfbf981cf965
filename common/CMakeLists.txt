# The shared library: one static library per concept folder, gathered into fedec::common.
set(FEDEC_COMMON_PARTS base tensor nn models data embed fl net)
fedec_add_subdirectories(${FEDEC_COMMON_PARTS})
# A robot's own recordings: linked by the tools that import them, not by every daemon.
fedec_add_subdirectories(recording)

add_library(fedec_common INTERFACE)
foreach(part ${FEDEC_COMMON_PARTS})
  if(TARGET fedec_${part})
    target_link_libraries(fedec_common INTERFACE fedec_${part})
  endif()
endforeach()
add_library(fedec::common ALIAS fedec_common)
