// `hierface upgrade MODEL [-o OUT]`: rewrites the appearance part (/layout,
// /corpus, /nodes) of a model made before issue 12 in today's layout —
// every large dataset aligned so that it is used in place from a mapping
// of the file — so it loads as fast as a new model. Everything else
// (/speech, /tracker, /synth, the model id) is copied as it is. Older files load
// without it, more slowly: their unaligned tables are read into memory
// when first used (docs/file-formats.md).
#include "commands.hpp"
#include "common_options.hpp"
#include "model_input.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

#include <cstdio>

namespace hf::cli {

namespace {

struct UpgradeOptions {
    std::string model, out, lut;
};

void declare(CLI::App& app, UpgradeOptions& o)
{
    app.add_option("MODEL", o.model)->required();
    addOut(app, o.out, "FILE", "model to write (default: MODEL)");
    option(app, "--lut", o.lut, "PRECISION",
           "store the colour look-up tables as float32 or float16 (half the bytes; default: as stored)")
        ->check(oneOf({"float32", "float16"}));
}

}  // namespace

int runUpgrade(int argc, char** argv)
{
    UpgradeOptions o;
    Parser p("upgrade", "MODEL [-o OUT.hface] [--lut float32|float16]",
             "Rewrites the appearance part of MODEL (/layout, /corpus, /nodes) in the current layout: aligned\n"
             "datasets, mapped from the file rather than read into memory when used. Other groups and the\n"
             "model id are kept. Writes MODEL itself unless -o is given (atomically either way).");
    if (!p.parse(argc, argv, o)) return 0;
    const std::string& in = o.model;
    const std::string& out = o.out.empty() ? in : o.out;
    const std::string& lut = o.lut;
    model::SpeakerModel model = *loadAppearanceModel(in);  // copies share the file's tables
    if (!lut.empty())
        for (auto& n : model.nodes)
            if (!n.lut.empty()) n.lut.setPrecision(lut == "float16" ? model::LutPrecision::Float16 : model::LutPrecision::Float32);
    // A new file, not an update of a copy: libhdf5 does not give the space
    // of the replaced /nodes back, so an updated file would only grow.
    const io::ModelReader source(in);
    io::ModelWriter w = io::ModelWriter::create(out, source.modelId());
    for (const char* group : {"/speech", "/tracker", "/synth"})
        if (source.has(group)) w.copyGroup(in, group);
    model.save(w);
    w.commit();
    std::printf("upgrade: %s (%zu nodes)\n", out.c_str(), model.nodes.size());
    return 0;
}

}  // namespace hf::cli
