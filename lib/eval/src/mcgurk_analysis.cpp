// Aggregation of McGurk result files (mcgurk.hpp).
#include "hierface/eval/mcgurk.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <tuple>

namespace hf::eval::mcgurk {

double Counts::mcgurkRate() const
{
    return answered() > 0 ? double(mcgurk) / answered() : std::numeric_limits<double>::quiet_NaN();
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

long long area(const std::string& size)
{
    const auto x = size.find('x');
    if (x == std::string::npos) return 0;
    try {
        return std::stoll(size.substr(0, x)) * std::stoll(size.substr(x + 1));
    } catch (...) {
        return 0;  // a label the manifest did not check: sorted first, by name
    }
}

// The sizes of one block's trials, smallest area first.
std::vector<std::string> sizesByArea(const std::vector<Results>& results, Block block)
{
    std::set<std::string> all;
    for (const Results& r : results) {
        if (block == Block::McGurk)
            for (const TrialAnswer& t : r.trials) all.insert(t.size);
        else
            for (const TuringAnswer& t : r.turing) all.insert(t.size);
    }
    std::vector<std::string> sizes(all.begin(), all.end());
    std::stable_sort(sizes.begin(), sizes.end(), [](const std::string& a, const std::string& b) { return area(a) < area(b); });
    return sizes;
}

void add(Counts& c, const Coding* coding, bool anyScheme)
{
    ++c.clips;
    if (!coding) {
        ++c.skipped;
        return;
    }
    if (anyScheme) {
        (coding->any == AnyCode::Audio ? c.audio : c.mcgurk)++;
        c.unlisted += coding->anyListed ? 0 : 1;
    } else {
        switch (coding->expected) {
        case ExpectedCode::Audio: ++c.audio; break;
        case ExpectedCode::McGurk: ++c.mcgurk; break;
        case ExpectedCode::Other: ++c.other; break;
        }
        c.unlisted += coding->expectedListed ? 0 : 1;
    }
}

void add(SchemeCounts& c, const Coding* coding)
{
    add(c.any, coding, true);
    add(c.expected, coding, false);
}

int typeIndex(VideoType t)
{
    return t == VideoType::Real ? 0 : 1;
}

// The manifest's McGurk trials in manifest order (the list the page shuffles).
std::vector<std::string> manifestTrials(const Manifest& m)
{
    std::vector<std::string> ids;
    for (const Stimulus& s : m.stimuli)
        if (s.block == Block::McGurk && !s.practice) ids.push_back(s.id);
    return ids;
}

// The trials as presented compared with the seeded order over the
// manifest's trials; a run cut short must match a prefix of it.
bool orderMatches(const Results& r, const std::vector<std::string>& trials)
{
    std::vector<const TrialAnswer*> shown;
    for (const TrialAnswer& t : r.trials) shown.push_back(&t);
    std::stable_sort(shown.begin(), shown.end(), [](const TrialAnswer* a, const TrialAnswer* b) { return a->index < b->index; });
    const std::vector<int> order = seededOrder(orderSeed(r.participant, "trials"), int(trials.size()));
    if (shown.size() > order.size()) return false;
    for (size_t k = 0; k < shown.size(); ++k)
        if (shown[k]->index != int(k) || shown[k]->stimulus != trials[size_t(order[k])]) return false;
    return true;
}

// One participant's per-cell answered and McGurk counts for each scheme.
struct CellTally {
    int answered = 0, mcgurkAny = 0, mcgurkExpected = 0;
};

AnovaReport anovaOf(const std::vector<std::map<std::pair<int, int>, CellTally>>& tallies, const std::vector<Results>& results,
                    size_t sizes, bool anyScheme)
{
    AnovaReport rep;
    std::vector<std::vector<std::vector<double>>> y;
    for (size_t p = 0; p < tallies.size(); ++p) {
        std::vector<std::vector<double>> cells(2, std::vector<double>(sizes, kNaN));
        bool complete = true;
        for (int type = 0; type < 2; ++type)
            for (size_t s = 0; s < sizes; ++s) {
                const auto it = tallies[p].find({type, int(s)});
                if (it == tallies[p].end() || it->second.answered == 0) {
                    complete = false;
                    continue;
                }
                cells[size_t(type)][s] = double(anyScheme ? it->second.mcgurkAny : it->second.mcgurkExpected) / it->second.answered;
            }
        if (complete) y.push_back(std::move(cells));
        else rep.excluded.push_back(results[p].participant);
    }
    if (y.size() >= 2 && sizes >= 2) {
        rep.anova = rmAnova2(y);
        rep.computed = true;
    }
    return rep;
}

std::vector<TuringRow> turingRows(const std::vector<Results>& results, const std::vector<std::string>& sizes)
{
    bool any = false;
    for (const Results& r : results) any = any || !r.turing.empty();
    if (!any) return {};
    std::vector<TuringRow> rows;
    std::vector<std::string> labels = sizes;
    labels.push_back("all");
    for (const std::string& label : labels) {
        TuringRow row;
        row.size = label;
        double confidenceSum = 0;
        int confidenceCount = 0;
        for (const Results& r : results)
            for (const TuringAnswer& t : r.turing) {
                if (label != "all" && t.size != label) continue;
                if (!t.judged) {
                    ++row.skipped;
                    continue;
                }
                ++row.answered;
                row.correct += *t.judged == t.type ? 1 : 0;
                const bool saidComputer = *t.judged == VideoType::Synthetic;
                if (t.type == VideoType::Synthetic) {
                    ++row.synthAnswered;
                    row.synthCalledComputer += saidComputer ? 1 : 0;
                } else {
                    ++row.realAnswered;
                    row.realCalledComputer += saidComputer ? 1 : 0;
                }
                if (t.confidence > 0) {
                    confidenceSum += t.confidence;
                    ++confidenceCount;
                }
            }
        row.meanConfidence = confidenceCount > 0 ? confidenceSum / confidenceCount : kNaN;
        row.test = binomialTest(row.correct, row.answered, 0.5);
        rows.push_back(row);
    }
    return rows;
}

}  // namespace

Analysis analyse(const TupleTable& table, const std::vector<Results>& results, const Manifest* manifest)
{
    Analysis a;
    a.sizes = sizesByArea(results, Block::McGurk);
    const auto sizeIndex = [&](const std::string& s) { return int(std::find(a.sizes.begin(), a.sizes.end(), s) - a.sizes.begin()); };
    const std::vector<std::string> trials = manifest ? manifestTrials(*manifest) : std::vector<std::string>{};

    std::vector<SchemeCounts> cells(2 * a.sizes.size());
    std::map<std::tuple<size_t, int, int>, SchemeCounts> byTuple;  // (table index, type, size)
    std::map<std::pair<std::string, std::string>, int> unlisted;
    std::vector<std::map<std::pair<int, int>, CellTally>> tallies(results.size());

    for (size_t p = 0; p < results.size(); ++p) {
        const Results& r = results[p];
        ParticipantRow row;
        row.participant = r.participant;
        row.file = r.file;
        row.closing = r.closing;
        std::set<std::string> answered;
        for (const TrialAnswer& t : r.trials) {
            const Tuple* tuple = table.find(t.tuple);
            if (!tuple) throw FormatError(r.file + ":" + std::to_string(t.line) + ": tuple \"" + t.tuple + "\" is not in " + table.name + ".");
            if (tuple->practice)
                throw FormatError(r.file + ":" + std::to_string(t.line) + ": tuple \"" + t.tuple + "\" is a practice tuple, not a trial.");
            Coding coding;
            if (!t.skipped) coding = codeAnswer(*tuple, t.answer);
            const Coding* c = t.skipped ? nullptr : &coding;
            const int type = typeIndex(t.type), size = sizeIndex(t.size);
            add(cells[size_t(type) * a.sizes.size() + size_t(size)], c);
            add(byTuple[{size_t(tuple - table.tuples.data()), type, size}], c);
            add(type == 0 ? row.real : row.synthetic, c);
            row.replays += t.replays;
            answered.insert(t.stimulus);
            a.skipped += t.skipped ? 1 : 0;
            if (c) {
                CellTally& tally = tallies[p][{type, size}];
                ++tally.answered;
                tally.mcgurkAny += c->any == AnyCode::McGurk ? 1 : 0;
                tally.mcgurkExpected += c->expected == ExpectedCode::McGurk ? 1 : 0;
                if (!c->anyListed && !c->expectedListed) ++unlisted[{tuple->id, normaliseAnswer(t.answer)}];
            }
        }
        if (manifest) {
            for (const std::string& id : trials) row.missing += answered.count(id) ? 0 : 1;
            row.orderMatches = orderMatches(r, trials);
        }
        a.participants.push_back(std::move(row));
    }

    for (int type = 0; type < 2; ++type)
        for (size_t s = 0; s < a.sizes.size(); ++s)
            a.cells.push_back({type == 0 ? VideoType::Real : VideoType::Synthetic, a.sizes[s], cells[size_t(type) * a.sizes.size() + s]});
    for (const auto& [key, counts] : byTuple)
        a.tuples.push_back({table.tuples[std::get<0>(key)].id, std::get<1>(key) == 0 ? VideoType::Real : VideoType::Synthetic,
                            a.sizes[size_t(std::get<2>(key))], counts});
    for (const auto& [key, count] : unlisted) a.unlisted.push_back({key.first, key.second, count});
    a.anovaAny = anovaOf(tallies, results, a.sizes.size(), true);
    a.anovaExpected = anovaOf(tallies, results, a.sizes.size(), false);
    a.turing = turingRows(results, sizesByArea(results, Block::Turing));
    return a;
}

}  // namespace hf::eval::mcgurk
