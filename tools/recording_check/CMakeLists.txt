# Checks of `fedec import` against the synthetic world's truth (evaluation).
fedec_add_library(NAME fedec_recording_check ALIAS fedec::recording_check
  SOURCES label_agreement.cc validation_mix.cc
  DEPS fedec::data fedec::sim fmt::fmt OpenCV::fedec)
