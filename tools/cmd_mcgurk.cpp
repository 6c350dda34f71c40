// hierface mcgurk stimuli|analyse|serve: the McGurk perceptual test
// (docs/mcgurk.md). This file dispatches and holds `serve`, which runs
// Python's static HTTP server as a child process (/usr/bin/python3 -m
// http.server, bound to 127.0.0.1) instead of a server of our own: the page
// only needs files served, and the page itself reports clips that fail to load.
#include "cli.hpp"
#include "commands.hpp"
#include "subprocess.hpp"

#include "hierface/core/error.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

namespace hf::cli {

namespace {

// Whether 127.0.0.1:port can be bound now (so a busy port is one clear
// sentence here rather than a Python traceback).
bool portFree(int port)
{
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0) return false;
    int yes = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);  // as http.server does
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(uint16_t(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const bool ok = bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    close(fd);
    return ok;
}

int runMcgurkServe(int argc, char** argv)
{
    std::string dir;
    int port = 8000;
    Parser p("mcgurk serve", "DIR [--port N]",
             "Serves a stimuli folder (hierface mcgurk stimuli) on this machine only (127.0.0.1) and prints its\n"
             "URL; stop with Ctrl-C. The folder can also be opened from the disk (index.html); a server is for\n"
             "browsers that refuse local video. Runs /usr/bin/python3 -m http.server.");
    p.app.add_option("DIR", dir)->required();
    option(p.app, "--port", port, "N", "TCP port")->check(between(1, 65535));
    if (!p.parse(argc, argv)) return 0;
    for (const char* f : {"index.html", "manifest.js"})
        if (!std::filesystem::is_regular_file(dir + "/" + f))
            throw DataError(dir + " is not a stimuli folder: it has no " + f + " (make one with hierface mcgurk stimuli).");
    if (access("/usr/bin/python3", X_OK) != 0) throw IoError("/usr/bin/python3 is missing (it serves the folder).");
    if (!portFree(port)) throw IoError("port " + std::to_string(port) + " is in use; choose another with --port.");
    std::printf("Serving %s at http://127.0.0.1:%d/index.html (Ctrl-C stops)\n", dir.c_str(), port);
    std::fflush(stdout);
    const int rc = runProgram({"/usr/bin/python3", "-m", "http.server", std::to_string(port), "--bind", "127.0.0.1",
                               "--directory", dir});
    // Ctrl-C reaches the server too (same process group): a normal end.
    return rc == 0 || rc == 128 + SIGINT || rc == 128 + SIGTERM ? 0 : 1;
}

}  // namespace

int runMcgurk(int argc, char** argv)
{
    const char* usage = "usage: hierface mcgurk stimuli|analyse|serve [ARGS...] (hierface mcgurk SUBCOMMAND --help)\n"
                        "  stimuli  make the clips, manifest and web runner of a McGurk test from a corpus and a model\n"
                        "  analyse  code and analyse participants' result files: analysis.json, CSV, index.html + plots\n"
                        "  serve    serve a stimuli folder on localhost and print its URL";
    if (argc < 1) throw UsageError(std::string("a subcommand is required\n") + usage);
    const std::string sub = argv[0];
    if (sub == "--help" || sub == "-h") {
        std::puts(usage);
        return 0;
    }
    if (sub == "stimuli") return runMcgurkStimuli(argc - 1, argv + 1);
    if (sub == "analyse" || sub == "analyze") return runMcgurkAnalyse(argc - 1, argv + 1);
    if (sub == "serve") return runMcgurkServe(argc - 1, argv + 1);
    throw UsageError("unknown subcommand '" + sub + "'\n" + usage);
}

}  // namespace hf::cli
