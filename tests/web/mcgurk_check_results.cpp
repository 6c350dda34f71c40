// Reads McGurk result files the way an analysis would and prints what the
// browser test (mcgurk_runner.mjs) checks, one JSON object on stdout:
//   mcgurk_check_results TUPLES.tsv MANIFEST.json RESULTS.json...
// Exit 0 when every file parses and the analysis runs; 1 with the library's
// error message on stderr otherwise.
#include "hierface/core/error.hpp"
#include "hierface/eval/mcgurk.hpp"

#include <nlohmann/json.hpp>

#include <iostream>

namespace mg = hf::eval::mcgurk;

int main(int argc, char** argv)
{
    if (argc < 4) {
        std::cerr << "usage: mcgurk_check_results TUPLES.tsv MANIFEST.json RESULTS.json...\n";
        return 2;
    }
    try {
        const mg::TupleTable table = mg::loadTuples(argv[1]);
        const mg::Manifest manifest = mg::loadManifest(argv[2]);
        mg::checkManifest(manifest, table);
        std::vector<mg::Results> results;
        for (int i = 3; i < argc; ++i) results.push_back(mg::loadResults(argv[i]));
        const mg::Analysis a = mg::analyse(table, results, &manifest);

        nlohmann::ordered_json out;
        out["skipped"] = a.skipped;
        for (size_t p = 0; p < a.participants.size(); ++p) {
            const mg::ParticipantRow& row = a.participants[p];
            nlohmann::ordered_json j;
            j["participant"] = row.participant;
            j["order_matches"] = row.orderMatches;
            j["missing"] = row.missing;
            j["replays"] = row.replays;
            j["answered"] = row.real.any.answered() + row.synthetic.any.answered();
            j["skipped"] = row.real.any.skipped + row.synthetic.any.skipped;
            j["mcgurk_any"] = row.real.any.mcgurk + row.synthetic.any.mcgurk;
            j["turing_answered"] = int(results[p].turing.size());
            j["replay_used"] = row.closing.replayUsed;
            out["participants"].push_back(j);
        }
        for (const mg::CellRow& c : a.cells)
            out["cells"].push_back({{"type", mg::toString(c.type)}, {"size", c.size}, {"clips", c.counts.any.clips},
                                    {"mcgurk_any", c.counts.any.mcgurk}, {"mcgurk_expected", c.counts.expected.mcgurk}});
        for (const mg::TuringRow& t : a.turing)
            out["turing"].push_back({{"size", t.size}, {"answered", t.answered}, {"correct", t.correct}, {"p", t.test.pTwoSided}});
        std::cout << out.dump() << "\n";
        return 0;
    } catch (const hf::Error& e) {
        std::cerr << e.what() << "\n";
        return 1;
    }
}
