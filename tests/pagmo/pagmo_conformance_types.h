// The pagmo solvers' traits for the typed conformance suite (tests/solvers/conformance_test.cc).
// Included by that file inside namespace kinetune::solvers::{anonymous}: declarations only, no
// #include (pagmo_conformance_test.cc includes pagmo_solvers.h first).

template <class O>
struct PagmoTraits {
  using Options = O;
  static Options Defaults() { return O{}; }
  static std::unique_ptr<Solver> Make(const Options& o) {
    return std::make_unique<PagmoSolver<O>>(o);
  }
  static SolverOptions& Common(Options& o) { return o; }
  // pagmo handles the box itself (clipping, or resampling in de); nothing to choose.
  static void SetBoundHandling(Options&, BoundHandling) {}
  static void SetUnlimitedIterations(Options& o) { o.stop.max_iterations = 0; }
  static void Invalidate(Options& o) { o.population_size = 1; }
  static constexpr const char* kBadField = "population_size";
  // One generation: population_size evaluations, 2 * population_size for bee_colony.
  static std::int64_t MaxEvaluationsPerIteration(const Options& o) {
    const std::int64_t per = std::is_same_v<O, PagmoAbcOptions> ? 2 : 1;
    return per * o.population_size;
  }
};

using SolverTypes =
    ::testing::Types<PagmoTraits<PagmoAbcOptions>, PagmoTraits<PagmoDeOptions>,
                     PagmoTraits<PagmoSadeOptions>, PagmoTraits<PagmoPsoOptions>,
                     PagmoTraits<PagmoCmaesOptions>, PagmoTraits<PagmoSgaOptions>,
                     PagmoTraits<PagmoXnesOptions>>;

class TraitsNames {
 public:
  template <class T>
  static std::string GetName(int i) {
    static const char* names[] = {"PagmoAbc",   "PagmoDe",  "PagmoSade", "PagmoPso",
                                  "PagmoCmaes", "PagmoSga", "PagmoXnes"};
    return names[i];
  }
};
