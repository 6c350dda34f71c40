// Tuple tables and the coding of answers (mcgurk.hpp).
#include "hierface/eval/mcgurk.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/core/text.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

namespace hf::eval::mcgurk {

std::string normaliseAnswer(const std::string& raw)
{
    std::string out;
    bool gap = false;
    for (const char ch : raw) {
        const auto c = static_cast<unsigned char>(ch);
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
            gap = !out.empty();
            continue;
        }
        const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c >= 0x80;
        if (!keep) continue;  // "D." -> "d", "k-nock" -> "knock"
        if (gap) out.push_back(' ');
        gap = false;
        out.push_back(c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : char(c));
    }
    return out;
}

const Tuple* TupleTable::find(const std::string& id) const
{
    for (const Tuple& t : tuples)
        if (t.id == id) return &t;
    return nullptr;
}

namespace {

const char* const kColumns[] = {"id", "audio", "video", "mcgurk", "role", "any_audio", "any_mcgurk",
                                "expected_audio", "expected_mcgurk", "source"};

std::vector<std::string> splitTabs(const std::string& line)
{
    std::vector<std::string> fields;
    std::string::size_type start = 0;
    for (;;) {
        const auto tab = line.find('\t', start);
        fields.push_back(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
        if (tab == std::string::npos) return fields;
        start = tab + 1;
    }
}

std::string trim(const std::string& s)
{
    const auto b = s.find_first_not_of(" \r");
    if (b == std::string::npos) return {};
    return s.substr(b, s.find_last_not_of(" \r") - b + 1);
}

// A comma-separated list of spellings, normalised, with `word` first and no
// repeats.
std::vector<std::string> spellings(const std::string& field, const std::string& word)
{
    std::vector<std::string> out;
    if (!word.empty()) out.push_back(word);
    for (const std::string& raw : splitCommas(field, EmptyFields::Skip)) {
        const std::string s = normaliseAnswer(raw);
        if (!s.empty() && std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
    }
    return out;
}

bool contains(const std::vector<std::string>& list, const std::string& s)
{
    return std::find(list.begin(), list.end(), s) != list.end();
}

// A spelling both audio and McGurk in one scheme, or empty.
std::string firstShared(const std::vector<std::string>& a, const std::vector<std::string>& b)
{
    for (const std::string& s : a)
        if (contains(b, s)) return s;
    return {};
}

}  // namespace

TupleTable parseTuples(const std::string& text, const std::string& name)
{
    TupleTable table;
    table.name = name;
    std::map<std::string, int> column;  // header name -> field index
    std::map<std::string, int> idLine;
    std::istringstream in(text);
    std::string line;
    for (int lineNo = 1; std::getline(in, line); ++lineNo) {
        const auto err = [&](const std::string& msg) { return FormatError(name + ":" + std::to_string(lineNo) + ": " + msg); };
        if (trim(line).empty() || trim(line)[0] == '#') continue;
        const std::vector<std::string> fields = splitTabs(line);
        if (column.empty()) {
            for (size_t i = 0; i < fields.size(); ++i) {
                const std::string h = trim(fields[i]);
                if (std::find(std::begin(kColumns), std::end(kColumns), h) == std::end(kColumns))
                    throw err("unknown column \"" + h + "\" in the header (the columns are id, audio, video, mcgurk, role, any_audio, any_mcgurk, expected_audio, expected_mcgurk, source, tab-separated).");
                if (!column.emplace(h, int(i)).second) throw err("column \"" + h + "\" appears twice in the header.");
            }
            for (const char* need : {"audio", "video", "mcgurk"})
                if (!column.count(need)) throw err(std::string("the header has no \"") + need + "\" column (a tuple table starts with a tab-separated header line).");
            continue;
        }
        if (fields.size() > column.size()) throw err("has " + std::to_string(fields.size()) + " fields, the header " + std::to_string(column.size()) + ".");
        const auto field = [&](const char* key) {
            const auto it = column.find(key);
            return it != column.end() && size_t(it->second) < fields.size() ? trim(fields[size_t(it->second)]) : std::string();
        };
        Tuple t;
        t.audio = normaliseAnswer(field("audio"));
        t.video = normaliseAnswer(field("video"));
        t.mcgurk = normaliseAnswer(field("mcgurk"));
        if (t.audio.empty() || t.video.empty() || t.mcgurk.empty()) throw err("a tuple needs an audio, a video and a McGurk word.");
        t.id = field("id").empty() ? t.audio + "-" + t.video + "-" + t.mcgurk : field("id");
        const std::string role = field("role");
        if (role == "practice") t.practice = true;
        else if (!role.empty() && role != "trial") throw err("role \"" + role + "\" is neither trial nor practice.");
        t.anyAudio = spellings(field("any_audio"), t.audio);
        t.anyMcgurk = spellings(field("any_mcgurk"), t.mcgurk);
        t.expectedAudio = spellings(field("expected_audio"), t.audio);
        t.expectedMcgurk = spellings(field("expected_mcgurk"), t.mcgurk);
        t.source = field("source");
        // The any scheme's audio must hold the expected audio (Table 12.3's
        // audio is the strict subset of Table 12.2's); a spelling cannot be
        // audio and McGurk at once.
        for (const std::string& s : t.expectedAudio)
            if (!contains(t.anyAudio, s)) t.anyAudio.push_back(s);
        if (const std::string s = firstShared(t.anyAudio, t.anyMcgurk); !s.empty())
            throw err("\"" + s + "\" is both an audio and a McGurk spelling of the any scheme.");
        if (const std::string s = firstShared(t.anyAudio, t.expectedMcgurk); !s.empty())
            throw err("\"" + s + "\" is an audio spelling (any scheme) and an expected McGurk spelling.");
        if (const auto [it, fresh] = idLine.emplace(t.id, lineNo); !fresh)
            throw err("tuple \"" + t.id + "\" is already on line " + std::to_string(it->second) + ".");
        table.tuples.push_back(std::move(t));
    }
    if (column.empty()) throw FormatError(name + ":1: no header line: not a McGurk tuple table.");
    if (table.tuples.empty()) throw FormatError(name + ":1: the table has no tuple.");
    return table;
}

TupleTable loadTuples(const std::string& path)
{
    return parseTuples(readTextFile(path), path);
}

Coding codeAnswer(const Tuple& tuple, const std::string& answer)
{
    const std::string a = normaliseAnswer(answer);
    if (a.empty()) throw InvalidArgument("a skipped clip (empty answer) has no coding.");
    Coding c;
    const bool anyAudio = contains(tuple.anyAudio, a);
    c.any = anyAudio ? AnyCode::Audio : AnyCode::McGurk;
    c.anyListed = anyAudio || contains(tuple.anyMcgurk, a);
    if (contains(tuple.expectedAudio, a)) c.expected = ExpectedCode::Audio;
    else if (contains(tuple.expectedMcgurk, a)) c.expected = ExpectedCode::McGurk;
    else c.expected = ExpectedCode::Other;
    c.expectedListed = c.expected != ExpectedCode::Other;
    return c;
}

const char* toString(AnyCode c)
{
    return c == AnyCode::Audio ? "audio" : "mcgurk";
}

const char* toString(ExpectedCode c)
{
    switch (c) {
    case ExpectedCode::Audio: return "audio";
    case ExpectedCode::McGurk: return "mcgurk";
    case ExpectedCode::Other: return "other";
    }
    return "other";
}

}  // namespace hf::eval::mcgurk
