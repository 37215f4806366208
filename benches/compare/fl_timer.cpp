// fuzzylite 6.0 side of the comparison (built by run.sh against libfuzzylite-dev, -O2).
//
//   fl_timer eval ENGINE.fll INPUTS.csv RESOLUTION MIN_SECONDS OUTPUTS.csv
//       Loads the engine, sets the Centroid resolution, evaluates every input row (one
//       warm-up pass, then timed passes until MIN_SECONDS), writes the outputs of the last
//       pass (after timing) and prints one JSON line with the measured rate.
//   fl_timer load FILE.fcl REPEATS
//       Reads the file into memory, then times FclImporter::fromString REPEATS times and
//       checks that every rule loaded (the importer swallows rule errors).
//
// Exit status is non-zero on any error; run.sh also checks the JSON line, since
// fuzzylite itself reports some errors only as text.
#include <fl/Headers.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

double now() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

std::string read_all(const std::string& path) {
    std::ifstream in(path.c_str(), std::ios::binary);
    if (!in) throw std::runtime_error("cannot open " + path);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// CSV with a header line; returns rows, checks the column count.
std::vector<std::vector<double> > read_csv(const std::string& path, std::size_t cols) {
    std::istringstream in(read_all(path));
    std::string line;
    std::getline(in, line);
    std::vector<std::vector<double> > rows;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        std::vector<double> row;
        const char* p = line.c_str();
        char* end = 0;
        while (*p) {
            row.push_back(std::strtod(p, &end));
            if (end == p) throw std::runtime_error("bad number in " + path);
            p = end;
            if (*p == ',') ++p;
        }
        if (row.size() != cols) throw std::runtime_error("wrong column count in " + path);
        rows.push_back(row);
    }
    return rows;
}

int eval_mode(char** argv) {
    const std::string fll = argv[2], csv = argv[3], outpath = argv[6];
    const int resolution = std::atoi(argv[4]);
    const double min_seconds = std::atof(argv[5]);
    std::unique_ptr<fl::Engine> engine(fl::FllImporter().fromFile(fll));
    std::string status;
    if (!engine->isReady(&status)) throw std::runtime_error("engine not ready: " + status);
    if (engine->numberOfOutputVariables() != 1) throw std::runtime_error("expected one output");
    fl::OutputVariable* out = engine->getOutputVariable(0);
    fl::IntegralDefuzzifier* d = dynamic_cast<fl::IntegralDefuzzifier*>(out->getDefuzzifier());
    if (!d) throw std::runtime_error("defuzzifier is not integral");
    d->setResolution(resolution);
    const std::size_t ni = engine->numberOfInputVariables();
    std::vector<fl::InputVariable*> ins;
    for (std::size_t i = 0; i < ni; ++i) ins.push_back(engine->getInputVariable(i));
    const std::vector<std::vector<double> > rows = read_csv(csv, ni);
    std::vector<double> results(rows.size());

    // One warm-up pass, then whole passes until min_seconds have elapsed.
    std::size_t passes = 0;
    double t0 = 0, elapsed = 0;
    for (int pass = -1;; ++pass) {
        if (pass == 0) t0 = now();
        for (std::size_t r = 0; r < rows.size(); ++r) {
            for (std::size_t i = 0; i < ni; ++i) ins[i]->setValue(rows[r][i]);
            engine->process();
            results[r] = out->getValue();
        }
        if (pass >= 0) {
            ++passes;
            elapsed = now() - t0;
            if (elapsed >= min_seconds) break;
        }
    }
    std::FILE* f = std::fopen(outpath.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + outpath);
    for (std::size_t r = 0; r < results.size(); ++r) std::fprintf(f, "%.17g\n", results[r]);
    std::fclose(f);
    const double evals = double(passes) * double(rows.size());
    std::printf("{\"evals\": %.0f, \"seconds\": %.9g, \"evals_per_s\": %.9g}\n", evals, elapsed,
                evals / elapsed);
    return 0;
}

int load_mode(char** argv) {
    const std::string text = read_all(argv[2]);
    const int repeats = std::atoi(argv[3]);
    std::printf("{\"bytes\": %zu, \"seconds\": [", text.size());
    std::size_t rules = 0, loaded = 0;
    for (int k = 0; k < repeats; ++k) {
        const double t0 = now();
        std::unique_ptr<fl::Engine> engine(fl::FclImporter().fromString(text));
        const double t = now() - t0;
        std::printf("%s%.9g", k ? ", " : "", t);
        rules = loaded = 0;
        for (std::size_t b = 0; b < engine->numberOfRuleBlocks(); ++b) {
            fl::RuleBlock* rb = engine->getRuleBlock(b);
            for (std::size_t i = 0; i < rb->numberOfRules(); ++i) {
                ++rules;
                if (rb->getRule(i)->isLoaded()) ++loaded;
            }
        }
    }
    std::printf("], \"rules\": %zu, \"rules_loaded\": %zu}\n", rules, loaded);
    return rules == loaded && rules > 0 ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const std::string mode = argc > 1 ? argv[1] : "";
        if (mode == "eval" && argc == 7) return eval_mode(argv);
        if (mode == "load" && argc == 4) return load_mode(argv);
        std::fprintf(stderr, "usage: fl_timer eval ENGINE.fll INPUTS.csv RES MIN_S OUT.csv\n"
                             "       fl_timer load FILE.fcl REPEATS\n");
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fl_timer: %s\n", e.what());
        return 1;
    }
}
