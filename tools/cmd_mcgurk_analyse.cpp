// hierface mcgurk analyse RESULTS... -o DIR: codes and analyses the web
// runner's result files with lib/eval (hierface/eval/mcgurk.hpp) and writes
// DIR/analysis.json, tuples.csv, participants.csv, then the report
// (reports/mcgurk.py: index.html and the PNG figures).
#include "commands.hpp"
#include "common_options.hpp"
#include "report_runner.hpp"
#include "resources.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/eval/mcgurk.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

namespace fsys = std::filesystem;

namespace hf::cli {

using namespace eval::mcgurk;

namespace {

std::string percent(double rate)
{
    if (!std::isfinite(rate)) return "-";
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.1f %%", 100 * rate);
    return buf;
}

struct McgurkAnalyseOptions {
    std::vector<std::string> results;
    std::string out, manifest, tuples;
    bool noReport = false;
};

void declare(CLI::App& app, McgurkAnalyseOptions& o)
{
    app.add_option("RESULTS.json", o.results)->required();
    addOut(app, o.out, "DIR", "output folder")->required();
    option(app, "--manifest", o.manifest, "FILE", "the stimuli's manifest.json");
    option(app, "--tuples", o.tuples, "FILE", "tuple table (default: the manifest's, else the shipped grid-letters.tsv)");
    flag(app, "--no-report", o.noReport, "write the JSON and CSV only");
}

// The tuple table: --tuples, else the one the manifest names when it lies
// beside the manifest (the stimuli command copies it there), else the
// shipped grid-letters.tsv.
std::string tuplesFile(const McgurkAnalyseOptions& o, const Manifest* manifest)
{
    if (!o.tuples.empty()) return o.tuples;
    if (manifest && !manifest->tuples.empty()) {
        const fsys::path beside = fsys::path(o.manifest).parent_path() / manifest->tuples;
        if (fsys::is_regular_file(beside)) return beside.string();
    }
    return findResourceDir("data/mcgurk", "mcgurk") + "/grid-letters.tsv";
}

}  // namespace

int runMcgurkAnalyse(int argc, char** argv)
{
    McgurkAnalyseOptions o;
    Parser p("mcgurk analyse", "RESULTS.json... -o DIR [--manifest FILE] [--tuples FILE]",
             "Codes the answers of the web runner's result files (one per participant) with both schemes and\n"
             "analyses them (docs/mcgurk.md): McGurk rates by video type x size, per tuple and per participant,\n"
             "the type x size repeated-measures ANOVA, the Turing block's detection rates. Writes\n"
             "DIR/analysis.json (docs/file-formats.md), tuples.csv and participants.csv, then the report\n"
             "DIR/index.html with its PNG plots (reports/mcgurk.py; needs python3-matplotlib).\n"
             "--manifest (the stimuli folder's manifest.json) also counts trials a participant never reached and\n"
             "checks the presentation order; its tuple table is used when --tuples is not given.");
    if (!p.parse(argc, argv, o)) return 0;

    std::optional<Manifest> manifest;
    if (!o.manifest.empty()) manifest = loadManifest(o.manifest);
    const TupleTable table = loadTuples(tuplesFile(o, manifest ? &*manifest : nullptr));
    if (manifest) checkManifest(*manifest, table);
    std::vector<Results> results;
    for (const std::string& f : o.results) results.push_back(loadResults(f));
    const Analysis a = analyse(table, results, manifest ? &*manifest : nullptr);

    const std::string& out = o.out;
    std::error_code ec;
    fsys::create_directories(out, ec);
    if (ec || !isWritableDir(out)) throw IoError(out + ": cannot create or write the output folder.");
    writeTextAtomically(out + "/analysis.json", analysisJson(a, table));
    writeTextAtomically(out + "/tuples.csv", tupleRatesCsv(a));
    writeTextAtomically(out + "/participants.csv", participantRatesCsv(a));

    std::printf("mcgurk analyse: %zu participants, tuples %s, %d McGurk clips skipped\n", a.participants.size(),
                table.name.c_str(), a.skipped);
    std::printf("  %-10s %-9s %10s %10s\n", "type", "size", "any", "expected");
    for (const CellRow& c : a.cells)
        std::printf("  %-10s %-9s %10s %10s\n", toString(c.type), c.size.c_str(), percent(c.counts.any.mcgurkRate()).c_str(),
                    percent(c.counts.expected.mcgurkRate()).c_str());
    for (const auto& [name, r] : {std::pair<const char*, const AnovaReport*>{"any", &a.anovaAny}, {"expected", &a.anovaExpected}})
        if (r->computed)
            std::printf("  ANOVA (%s): type F(%g,%g) = %.2f p = %.3g; size F(%g,%g) = %.2f p = %.3g; interaction "
                        "F(%g,%g) = %.2f p = %.3g\n",
                        name, r->anova.a.df, r->anova.a.dfError, r->anova.a.f, r->anova.a.p, r->anova.b.df,
                        r->anova.b.dfError, r->anova.b.f, r->anova.b.p, r->anova.ab.df, r->anova.ab.dfError,
                        r->anova.ab.f, r->anova.ab.p);
    for (const ParticipantRow& r : a.participants)
        if (!r.orderMatches)
            std::fprintf(stderr, "hierface mcgurk analyse: warning: %s: the trials are not in the seeded order of the "
                                 "manifest.\n", r.file.c_str());
    std::printf("  -> %s/analysis.json, tuples.csv, participants.csv\n", out.c_str());
    if (o.noReport) return 0;
    makeReport("mcgurk", out);
    std::printf("  -> %s/index.html\n", out.c_str());
    return 0;
}

}  // namespace hf::cli
