# Federated-learning mechanisms: DBSCAN and eps selection, cluster identity, update
# validation, aggregation and metrics. Policy (when to cluster, what to reject) lives in
# server/.
fedec_add_library(NAME fedec_fl ALIAS fedec::fl
  SOURCES adjusted_rand_index.cc cluster_identity.cc dbscan.cc eps_auto.cc eps_gap.cc eps_silhouette.cc ipr.cc pairwise_distance.cc
          robust_aggregation.cc
          update_validation.cc update_validator.cc weighted_average.cc
  DEPS fedec::base fedec::tensor Eigen3::Eigen Threads::Threads)
# GCC 12 reports a false -Wmaybe-uninitialized inside its own avx512fintrin.h when Eigen's
# AVX-512 GEMM kernel is inlined (the `__m512 __Y = __Y;` idiom of _mm512_undefined_ps).
set_source_files_properties(pairwise_distance.cc PROPERTIES
  COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
