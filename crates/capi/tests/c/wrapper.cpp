// The C++ wrapper's error contract, run by tests/c_api.rs:
//   wrapper POLICY BAD.fgp
// wrong lengths, bad files and NaN states throw forcegen::Error with their code; a
// failed step writes nothing; moved-from handles are freed once.
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "forcegen.hpp"

static int checks = 0, failures = 0;

static void check(bool ok, const char *what, const std::string &detail = "") {
    ++checks;
    if (!ok) {
        ++failures;
        std::fprintf(stderr, "FAILED: %s (%s)\n", what, detail.c_str());
    }
}

template <class F>
static void throws(int code, const char *what, F f, const char *needle = nullptr) {
    try {
        f();
        check(false, what, "no exception");
    } catch (const forcegen::Error &e) {
        check(e.code() == code, what, "code " + std::to_string(e.code()) + ": " + e.what());
        if (needle) check(std::strstr(e.what(), needle) != nullptr, what, e.what());
    }
}

int main(int argc, char **argv) {
    if (argc != 3) return 2;
    const std::string path = argv[1], bad = argv[2];
    throws(FG_ERR_NOT_A_POLICY, "a truncated file", [&] { forcegen::Policy p(bad); }, "truncated");
    throws(FG_ERR_IO, "a missing file", [&] { forcegen::Policy p(path + ".missing"); });

    forcegen::Policy policy(path);
    check(policy.axes() == 2, "two axes");
    check(policy.axis_names() == std::vector<std::string>{"n", "p"}, "axis names");
    throws(FG_ERR_ARGUMENT, "an axis past the end", [&] { policy.axis_name(2); });

    forcegen::StepState state(policy);
    std::vector<double> x{0.001, 0.0}, v{0.0, 0.0}, a{0.0, 0.0};
    std::vector<double> f{-7.0, -7.0};
    std::vector<std::uint32_t> st{77, 77};
    std::vector<double> three{0.0, 0.0, 0.0};
    std::array<double, 1> one{0.0};
    throws(FG_ERR_ARGUMENT, "x of three values", [&] { policy.step(state, three, v, a, f, st); }, "`x` has 3");
    throws(FG_ERR_ARGUMENT, "a of one value", [&] { policy.step(state, x, v, one, f, st); }, "`a` has 1");
    std::vector<double> f1{0.0};
    throws(FG_ERR_ARGUMENT, "one force", [&] { policy.step(state, x, v, a, f1, st); }, "`force`");
    check(f[0] == -7.0 && st[0] == 77, "a refused step writes nothing");
    v[0] = NAN;
    throws(FG_ERR_NON_FINITE_STATE, "a NaN velocity", [&] { policy.step(state, x, v, a, f, st); }, "v_n");
    v[0] = 0.0;
    policy.step(state, x, v, a, f, st);
    check(std::isfinite(f[0]) && std::isfinite(f[1]), "a good step");

    // Moves: the moved-from handles are empty, freed once by the destructors.
    forcegen::Policy moved(std::move(policy));
    check(policy.get() == nullptr && moved.axes() == 2, "a moved policy");
    forcegen::StepState state2(std::move(state));
    throws(FG_ERR_NULL, "a step with a moved-from state", [&] { moved.step(state, x, v, a, f, st); });
    moved.step(state2, x, v, a, f, st);
    throws(FG_ERR_NULL, "a state of a moved-from policy", [&] { forcegen::StepState s(policy); });
    state2.reset();

    std::printf("%d checks, %d failed\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
