// Runs a policy file along a desired trajectory at 1 kHz, as a control loop would, and
// prints the median time of one step.
//
//   control_loop POLICY.fgp DESIRED.csv [--out FORCES.csv] [--no-wait]
//
// DESIRED.csv has a header row and the columns t, x_<axis>, v_<axis>, a_<axis> of every
// axis of the policy (`forcegen resample D.csv --rate 1000 --out DESIRED.csv` writes them
// from positions). Each cycle steps the policy once and waits for the next millisecond
// (--no-wait: no waiting, as fast as it goes). FORCES.csv gets t, f_<axis>...,
// status_<axis>... with every force in 17 significant digits (it reads back bit for bit).
//
// Build (see crates/capi/README.md):
//   c++ -std=c++17 -O2 control_loop.cpp $(pkg-config --cflags --libs forcegen) -o control_loop
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "forcegen.hpp"

namespace {

std::vector<std::string> split(const std::string &line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) {
        if (!field.empty() && field.back() == '\r') field.pop_back();
        out.push_back(field);
    }
    return out;
}

std::size_t column(const std::vector<std::string> &header, const std::string &name) {
    auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error("the desired trajectory has no column `" + name + "`");
    return static_cast<std::size_t>(it - header.begin());
}

}  // namespace

int main(int argc, char **argv) {
    std::vector<std::string> args(argv + 1, argv + argc);
    std::string out_path;
    bool wait = true;
    std::vector<std::string> positional;
    for (std::size_t k = 0; k < args.size(); ++k) {
        if (args[k] == "--out" && k + 1 < args.size()) {
            out_path = args[++k];
        } else if (args[k] == "--no-wait") {
            wait = false;
        } else {
            positional.push_back(args[k]);
        }
    }
    if (positional.size() != 2) {
        std::cerr << "usage: control_loop POLICY.fgp DESIRED.csv [--out FORCES.csv] [--no-wait]\n";
        return 2;
    }
    try {
        forcegen::Policy policy(positional[0]);
        const std::vector<std::string> axes = policy.axis_names();
        const std::size_t n = axes.size();

        // The whole trajectory is read before the loop starts: nothing but stepping in it.
        std::ifstream in(positional[1]);
        if (!in) throw std::runtime_error("cannot open " + positional[1]);
        std::string line;
        std::getline(in, line);
        const auto header = split(line);
        const std::size_t tc = column(header, "t");
        std::vector<std::size_t> xc, vc, ac;
        for (const auto &a : axes) {
            xc.push_back(column(header, "x_" + a));
            vc.push_back(column(header, "v_" + a));
            ac.push_back(column(header, "a_" + a));
        }
        std::vector<std::string> t;
        std::vector<double> xs, vs, as;
        while (std::getline(in, line)) {
            const auto f = split(line);
            if (f.size() != header.size()) throw std::runtime_error("row " + std::to_string(t.size() + 1) + ": wrong number of fields");
            t.push_back(f[tc]);
            for (std::size_t i = 0; i < n; ++i) {
                xs.push_back(std::strtod(f[xc[i]].c_str(), nullptr));
                vs.push_back(std::strtod(f[vc[i]].c_str(), nullptr));
                as.push_back(std::strtod(f[ac[i]].c_str(), nullptr));
            }
        }
        const std::size_t rows = t.size();
        std::vector<double> forces(rows * n);
        std::vector<std::uint32_t> status(rows * n);
        std::vector<double> step_ns(rows);

        forcegen::StepState state(policy);
        using clock = std::chrono::steady_clock;
        const auto period = std::chrono::microseconds(1000);
        auto next = clock::now();
        std::size_t late = 0;
        for (std::size_t k = 0; k < rows; ++k) {
            const std::size_t at = k * n;
            const auto start = clock::now();
            policy.step(state, &xs[at], n, &vs[at], n, &as[at], n, &forces[at], n, &status[at], n);
            const auto end = clock::now();
            step_ns[k] = std::chrono::duration<double, std::nano>(end - start).count();
            if (wait) {
                next += period;
                if (end > next) ++late;
                std::this_thread::sleep_until(next);
            }
        }

        if (!out_path.empty()) {
            std::FILE *out = std::fopen(out_path.c_str(), "w");
            if (!out) throw std::runtime_error("cannot write " + out_path);
            std::fprintf(out, "t");
            for (const auto &a : axes) std::fprintf(out, ",f_%s", a.c_str());
            for (const auto &a : axes) std::fprintf(out, ",status_%s", a.c_str());
            std::fprintf(out, "\n");
            for (std::size_t k = 0; k < rows; ++k) {
                std::fprintf(out, "%s", t[k].c_str());
                for (std::size_t i = 0; i < n; ++i) std::fprintf(out, ",%.17g", forces[k * n + i]);
                for (std::size_t i = 0; i < n; ++i) std::fprintf(out, ",%u", static_cast<unsigned>(status[k * n + i]));
                std::fprintf(out, "\n");
            }
            if (std::fclose(out) != 0) throw std::runtime_error("cannot write " + out_path);
        }
        std::vector<double> sorted = step_ns;
        std::sort(sorted.begin(), sorted.end());
        const double median = rows ? sorted[rows / 2] : 0.0;
        const double worst = rows ? sorted.back() : 0.0;
        std::printf("%zu steps of %zu axes%s: median step %.0f ns, slowest %.0f ns", rows, n,
                    wait ? " at 1 kHz" : " without waiting", median, worst);
        if (wait) std::printf(", %zu cycles late", late);
        std::printf(" (libforcegen %s)\n", forcegen::version());
    } catch (const forcegen::Error &e) {
        std::cerr << "control_loop: " << e.what() << " (FG_ERR code " << e.code() << ")\n";
        return 1;
    } catch (const std::exception &e) {
        std::cerr << "control_loop: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
