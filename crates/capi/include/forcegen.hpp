// forcegen.hpp: a header-only C++17 wrapper of forcegen.h (libforcegen).
//
//   forcegen::Policy policy("policy.fgp");       // throws forcegen::Error
//   forcegen::StepState state(policy);             // one per loop and thread
//   std::vector<double> f(policy.axes());
//   std::vector<std::uint32_t> st(policy.axes());
//   policy.step(state, x, v, a, f, st);            // any contiguous containers of axes() values
//
// A Policy is shared read-only (several threads may step it at once); each thread has its
// own StepState, which must not outlive its Policy. Errors are forcegen::Error exceptions
// carrying the FG_ERR_* code and the library's message.
#ifndef FORCEGEN_HPP
#define FORCEGEN_HPP

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "forcegen.h"

namespace forcegen {

/// An error of libforcegen: its FG_ERR_* code and message.
class Error : public std::runtime_error {
public:
    Error(int code, const std::string &message) : std::runtime_error(message), code_(code) {}
    /// The FG_ERR_* code.
    int code() const noexcept { return code_; }

private:
    int code_;
};

/// The library's version string ("0.1.0", ...).
inline const char *version() noexcept { return fg_version(); }

class Policy;

/// What one control loop keeps between steps of one policy (owns an fg_step_state).
class StepState {
public:
    /// A fresh state for `policy`.
    explicit StepState(const Policy &policy);
    StepState(const StepState &) = delete;
    StepState &operator=(const StepState &) = delete;
    StepState(StepState &&other) noexcept : s_(std::exchange(other.s_, nullptr)) {}
    StepState &operator=(StepState &&other) noexcept {
        if (this != &other) {
            fg_step_state_free(s_);
            s_ = std::exchange(other.s_, nullptr);
        }
        return *this;
    }
    ~StepState() { fg_step_state_free(s_); }

    /// Forgets the search cursors (call it when the motion jumps).
    void reset() {
        int code = fg_step_state_reset(s_);
        if (code != FG_OK) throw Error(code, "forcegen::StepState::reset: moved-from state");
    }
    /// The C handle.
    fg_step_state *get() noexcept { return s_; }

private:
    fg_step_state *s_;
};

/// A policy loaded from a file written by `forcegen fit` (owns an fg_policy).
class Policy {
public:
    /// Loads the policy file at `path`; throws Error (FG_ERR_IO, FG_ERR_NOT_A_POLICY,
    /// FG_ERR_VERSION) with the library's message.
    explicit Policy(const std::string &path) {
        char err[512];
        int code = fg_policy_load(path.c_str(), &p_, err, sizeof err);
        if (code != FG_OK) throw Error(code, err);
    }
    Policy(const Policy &) = delete;
    Policy &operator=(const Policy &) = delete;
    Policy(Policy &&other) noexcept : p_(std::exchange(other.p_, nullptr)) {}
    Policy &operator=(Policy &&other) noexcept {
        if (this != &other) {
            fg_policy_free(p_);
            p_ = std::exchange(other.p_, nullptr);
        }
        return *this;
    }
    ~Policy() { fg_policy_free(p_); }

    /// The number of axes: the length of every array step reads and writes.
    std::size_t axes() const noexcept { return fg_policy_axes(p_); }

    /// The name of axis `i` (policy order); throws Error past the last axis.
    std::string axis_name(std::size_t i) const {
        std::vector<char> buf(64);
        for (;;) {
            int code = fg_policy_axis_name(p_, i, buf.data(), buf.size());
            if (code == FG_OK) return std::string(buf.data());
            if (code != FG_ERR_BUFFER_TOO_SMALL) {
                throw Error(code, "forcegen::Policy::axis_name: axis " + std::to_string(i) +
                                      " of " + std::to_string(axes()));
            }
            buf.resize(buf.size() * 2);
        }
    }

    /// The names of every axis, in policy order.
    std::vector<std::string> axis_names() const {
        std::vector<std::string> names;
        for (std::size_t i = 0; i < axes(); ++i) names.push_back(axis_name(i));
        return names;
    }

    /// One control-loop step: axes() values each of x (m), v (m/s), a (m/s^2) in policy
    /// order give axes() forces (N) and FG_STATUS_* bits. Throws Error with FG_ERR_ARGUMENT
    /// when a length is not axes() (before calling the library), or the library's code and
    /// message (the outputs are then untouched). Does not allocate unless it throws.
    void step(StepState &state, const double *x, std::size_t nx, const double *v,
              std::size_t nv, const double *a, std::size_t na, double *force,
              std::size_t nforce, std::uint32_t *status, std::size_t nstatus) const {
        const std::size_t n = axes();
        const std::size_t lens[] = {nx, nv, na, nforce, nstatus};
        const char *names[] = {"x", "v", "a", "force", "status"};
        for (int k = 0; k < 5; ++k) {
            if (lens[k] != n) {
                throw Error(FG_ERR_ARGUMENT, std::string("forcegen::Policy::step: `") +
                                                 names[k] + "` has " +
                                                 std::to_string(lens[k]) +
                                                 " values, the policy has " +
                                                 std::to_string(n) + " axes");
            }
        }
        char err[256];
        int code = fg_policy_step(p_, state.get(), x, v, a, force, status, err, sizeof err);
        if (code != FG_OK) throw Error(code, err);
    }

    /// step with contiguous containers (std::vector, std::array, std::span, ...): anything
    /// with data() and size().
    template <class X, class V, class A, class F, class S>
    void step(StepState &state, const X &x, const V &v, const A &a, F &force, S &status) const {
        step(state, x.data(), x.size(), v.data(), v.size(), a.data(), a.size(), force.data(),
             force.size(), status.data(), status.size());
    }

    /// The C handle.
    const fg_policy *get() const noexcept { return p_; }

private:
    fg_policy *p_ = nullptr;
};

inline StepState::StepState(const Policy &policy) : s_(fg_step_state_new(policy.get())) {
    if (s_ == nullptr) throw Error(FG_ERR_NULL, "forcegen::StepState: moved-from policy");
}

}  // namespace forcegen

#endif  // FORCEGEN_HPP
