// The HTTP side of `strata edit` (cpp-httplib, Debian's libcpp-httplib-dev): the page, its
// assets and a JSON API over an editor::Session. Security, as Jupyter does it: a random token
// in the printed URL is required on every request; requests whose Host or Origin is not this
// server's are refused (DNS rebinding, cross-site requests); it listens on 127.0.0.1 unless
// told otherwise; files are listed only from the data search path and saved only into the
// workspace's folder.
#include "editor/server.h"

#include <httplib.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/install_paths.h"
#include "editor/session.h"

extern char** environ;

namespace strata::editor {
namespace {

namespace fs = std::filesystem;

std::string randomToken() {
    std::random_device device;
    std::string token;
    const char* digits = "0123456789abcdef";
    for (int i = 0; i < 32; ++i)
        token += digits[device() % 16];
    return token;
}

std::string readFile(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw Error("strata edit: cannot read the editor's page '" + file.string() + "'");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

void sendJson(httplib::Response& res, const Json& j, int status = 200) {
    res.status = status;
    res.set_content(j.dump(), "application/json");
}

void sendError(httplib::Response& res, const std::string& message, int status = 400) {
    sendJson(res, {{"error", message}}, status);
}

Json parseBody(const httplib::Request& req) {
    try {
        return req.body.empty() ? Json::object() : Json::parse(req.body);
    } catch (const Json::parse_error& e) {
        throw Error(std::string("the request is not JSON: ") + e.what());
    }
}

// Runs `handler`, turning engine errors into 400 responses with the engine's message.
template <typename F>
httplib::Server::Handler guarded(F handler) {
    return [handler](const httplib::Request& req, httplib::Response& res) {
        try {
            handler(req, res);
        } catch (const std::exception& e) {
            sendError(res, e.what());
        }
    };
}

// The value of cookie `name` in a Cookie header ("a=1; b=2"), or empty.
std::string cookieValue(const std::string& header, const std::string& name) {
    std::size_t start = 0;
    while (start < header.size()) {
        std::size_t end = header.find(';', start);
        if (end == std::string::npos)
            end = header.size();
        std::string item = header.substr(start, end - start);
        item.erase(0, item.find_first_not_of(' '));
        if (item.compare(0, name.size() + 1, name + "=") == 0)
            return item.substr(name.size() + 1);
        start = end + 1;
    }
    return {};
}

void openBrowser(const std::string& url) {
    const char* argv[] = {"xdg-open", url.c_str(), nullptr};
    pid_t pid = 0;
    if (posix_spawnp(&pid, "xdg-open", nullptr, nullptr, const_cast<char**>(argv), environ) != 0) {
        std::cerr << "strata edit: could not open a browser (xdg-open); open the URL yourself\n";
        return;
    }
    std::thread([pid] { waitpid(pid, nullptr, 0); }).detach();
}

}  // namespace

int edit(const ProcessorFactory& factory, const EditOptions& options) {
    if (options.port < 0 || options.port > 65535)
        throw UsageError("--port " + std::to_string(options.port) + ": expected 0 to 65535");
    // SIGINT and SIGTERM go to one thread that stops the server; blocked before any thread
    // starts so that every thread inherits the mask.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    const fs::path web = strataPaths().editor;
    const std::string page = readFile(web / "index.html");
    const std::string script = readFile(web / "editor.js");
    const std::string style = readFile(web / "editor.css");

    Session session(factory, options.workspace);
    const std::string token = randomToken();
    httplib::Server server;
    int port = options.port;
    if (port == 0) {
        port = server.bind_to_any_port(options.host);
        if (port < 0)
            throw Error("strata edit: cannot listen on " + options.host);
    } else if (!server.bind_to_port(options.host, port)) {
        throw Error("strata edit: cannot listen on " + options.host + ":" + std::to_string(port) +
                    " (in use? try --port 0 for any free port)");
    }
    const std::string authority = options.host + ":" + std::to_string(port);
    const std::string cookieName = "strata_token_" + std::to_string(port);
    std::vector<std::string> hosts{authority, "localhost:" + std::to_string(port),
                                   "127.0.0.1:" + std::to_string(port)};

    // Request bodies are edits and names: a megabyte is far more than any needs (a paste of a
    // whole workspace included); larger ones are refused with 413 before they are read.
    server.set_payload_max_length(std::size_t(1) << 20);
    server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
        if (!res.body.empty())
            return;
        if (res.status == 413)
            sendError(res, "refused: the request body is larger than 1 MiB", 413);
        else if (res.status == 404)
            sendError(res, "no such page: " + req.path, 404);
        else
            sendError(res, "refused: HTTP " + std::to_string(res.status), res.status);
    });
    server.set_pre_routing_handler([&](const httplib::Request& req, httplib::Response& res) {
        const std::string host = req.get_header_value("Host");
        if (std::find(hosts.begin(), hosts.end(), host) == hosts.end()) {
            sendError(res, "refused: the Host '" + host + "' is not this server", 403);
            return httplib::Server::HandlerResponse::Handled;
        }
        if (req.has_header("Origin")) {
            const std::string origin = req.get_header_value("Origin");
            bool ours = false;
            for (const auto& h : hosts)
                ours = ours || origin == "http://" + h;
            if (!ours) {
                sendError(res, "refused: a request from the foreign origin '" + origin + "'", 403);
                return httplib::Server::HandlerResponse::Handled;
            }
        }
        // The token comes in the URL (the page, the event stream, the preview image), a header
        // (the page's requests) or the cookie the page's load set (its script and style).
        std::string given = req.has_header("X-Strata-Token")
                                ? req.get_header_value("X-Strata-Token")
                                : req.get_param_value("token");
        if (given.empty())
            given = cookieValue(req.get_header_value("Cookie"), cookieName);
        if (given != token) {
            sendError(res,
                      "refused: the token is missing or wrong (use the URL strata edit printed)",
                      403);
            return httplib::Server::HandlerResponse::Handled;
        }
        res.set_header("Cache-Control", "no-store");
        res.set_header("X-Content-Type-Options", "nosniff");
        return httplib::Server::HandlerResponse::Unhandled;
    });

    server.Get("/", [&](const httplib::Request&, httplib::Response& res) {
        // Strict: a cross-site request never carries it. Named by port: cookies are shared by
        // every port of a host.
        res.set_header("Set-Cookie",
                       cookieName + "=" + token + "; Path=/; HttpOnly; SameSite=Strict");
        res.set_content(page, "text/html; charset=utf-8");
    });
    server.Get("/editor.js", [&](const httplib::Request&, httplib::Response& res) {
        res.set_content(script, "text/javascript; charset=utf-8");
    });
    server.Get("/editor.css", [&](const httplib::Request&, httplib::Response& res) {
        res.set_content(style, "text/css; charset=utf-8");
    });
    const Json processors = factory.describeAll();
    server.Get("/api/processors",
               [&](const httplib::Request&, httplib::Response& res) { sendJson(res, processors); });
    server.Get("/api/state", guarded([&](const httplib::Request&, httplib::Response& res) {
                   sendJson(res, session.state());
               }));
    server.Post("/api/edit", guarded([&](const httplib::Request& req, httplib::Response& res) {
                    sendJson(res, session.edit(parseBody(req)));
                }));
    server.Post("/api/undo", guarded([&](const httplib::Request&, httplib::Response& res) {
                    sendJson(res, session.undo());
                }));
    server.Post("/api/redo", guarded([&](const httplib::Request&, httplib::Response& res) {
                    sendJson(res, session.redo());
                }));
    server.Post("/api/save", guarded([&](const httplib::Request& req, httplib::Response& res) {
                    const Json body = parseBody(req);
                    sendJson(res, session.save(body.value("name", std::string())));
                }));
    server.Post("/api/camera", guarded([&](const httplib::Request& req, httplib::Response& res) {
                    sendJson(res, session.camera(parseBody(req)));
                }));
    server.Get("/api/files", guarded([&](const httplib::Request& req, httplib::Response& res) {
                   std::vector<std::string> extensions;
                   std::stringstream list(req.get_param_value("extensions"));
                   for (std::string ext; std::getline(list, ext, ',');)
                       if (!ext.empty())
                           extensions.push_back(ext);
                   sendJson(res, session.files(extensions));
               }));
    server.Get("/api/histogram", guarded([&](const httplib::Request& req, httplib::Response& res) {
                   sendJson(res, session.histogram(req.get_param_value("port")));
               }));
    server.Get("/api/preview.png", [&](const httplib::Request&, httplib::Response& res) {
        auto [number, png] = session.preview();
        if (png.empty()) {
            sendError(res, "no preview yet", 404);
            return;
        }
        res.set_header("X-Strata-Render", std::to_string(number));
        res.set_content(png, "image/png");
    });
    // Server-sent events: "change" whenever the state changed (an edit, a finished render).
    server.Get("/api/events", [&](const httplib::Request&, httplib::Response& res) {
        res.set_chunked_content_provider(
            "text/event-stream",
            [&session, seen = std::uint64_t(0)](std::size_t, httplib::DataSink& sink) mutable {
                const std::uint64_t now =
                    session.waitForChange(seen, std::chrono::milliseconds(10000));
                if (session.stopped())
                    return false;
                std::string message;
                if (now != seen) {
                    seen = now;
                    message = "event: change\ndata: {\"change\": " + std::to_string(now) + "}\n\n";
                } else {
                    message = ": still here\n\n";
                }
                return sink.write(message.data(), message.size());
            });
    });

    std::atomic<bool> signalled{false};
    std::thread signalWaiter([&] {
        int received = 0;
        sigwait(&signals, &received);
        signalled = true;
        std::cerr << "\nstrata edit: stopping\n";
        session.stop();
        server.stop();
    });

    const std::string url = "http://" + authority + "/?token=" + token;
    std::cout << "Strata editor on " << options.workspace << ": " << url << std::endl;
    if (options.openBrowser)
        openBrowser(url);
    server.listen_after_bind();
    // Stopped by a signal, or the server failed: then the waiter still waits; wake it.
    if (!signalled)
        kill(getpid(), SIGTERM);
    signalWaiter.join();
    return 0;
}

}  // namespace strata::editor
