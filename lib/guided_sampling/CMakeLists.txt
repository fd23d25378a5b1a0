# lcv::guided_sampling — the engine of the paper: constraint store, hypothesis pool, consistency,
# sampling strategies, exactly K verifications per frame. Depends on core and geometry; the
# verifier is the core Verifier interface, hypothesis cycles are solved through CycleSolver.
lcv_add_module(guided_sampling
  SOURCES
    src/constraint_store.cpp
    src/guided_sampler.cpp
    src/hypothesis_pool.cpp
    src/ranked_index.cpp
    src/strategy.cpp
  PUBLIC_DEPENDS
    lcv::core
    lcv::geometry)
