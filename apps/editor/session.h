#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/json_format.h"
#include "core/network.h"
#include "core/processor_factory.h"

namespace strata::editor {

// One network held in memory for `strata edit`, edited through the same engine calls as the
// command line (Workspace::applyAssignment's setJson, Network::connect, ...), with undo and
// redo, atomic saves, and a render thread for the live preview.
//
// Threads: HTTP handlers call edit(), state(), undo(), ...; the render thread runs the preview's
// part of the network. Both hold `mutex_` while touching the network, so an edit waits for a
// render in progress, and a render request made while one runs supersedes older requests (only
// the newest is rendered).
//
// Undo: every edit records the workspace text before it (Workspace::toString holds everything
// that is saved); undo and redo reload the network from such a text. Consecutive moves of the
// same node, and consecutive values of the same property (a slider dragged), merge into one step.
class Session {
public:
    // `file` need not exist yet (a new, empty workspace, saved there).
    Session(const ProcessorFactory& factory, std::filesystem::path file);
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    // The whole state the page shows: the workspace, every node with its description, values,
    // last run time and error, the file, unsaved edits, undo/redo, the preview.
    Json state();
    // Applies one edit ({"op": "add" | "remove" | "connect" | "disconnect" | "set" | "reset" |
    // "move" | "link" | "unlink" | "paste" | "preview", ...}). Throws Error with the engine's
    // message when it is refused; the network is then as before.
    Json edit(const Json& request);
    Json undo();
    Json redo();
    // Saves to the session's file, or (save as) to `name` inside the workspace's folder.
    Json save(const std::string& name);
    // Camera interaction on a FragmentCollector: {"id", "action": "orbit" | "pan" | "zoom" |
    // "release" | "fit", "dx", "dy", "factor"}; moving ones set cameraMoving (early discarding
    // applies), "release" clears it and renders the exact still frame; "fit" frames every input
    // from the current view direction (the collector's fit, kept as its camera).
    Json camera(const Json& request);

    // The newest preview image as PNG bytes, with its render number; empty before the first.
    std::pair<std::uint64_t, std::string> preview();
    // Waits until the render number exceeds `seen` or the timeout passes; returns the number.
    std::uint64_t waitForRender(std::uint64_t seen, std::chrono::milliseconds timeout);
    // Bumps on every change of the state (edits, renders).
    std::uint64_t waitForChange(std::uint64_t seen, std::chrono::milliseconds timeout);

    // The files the data search path offers for `extensions` (empty: all), as names relative
    // to their folder of the search path.
    Json files(const std::vector<std::string>& extensions);
    // Histogram (64 bins over the value range) of the volume on outport `path` after its last
    // run, for the transfer-function editor; null if there is none.
    Json histogram(const std::string& path);

    void stop();
    bool stopped();

private:
    void restore(const std::string& text);
    void keepPreview();
    void checkFileValue(const Property& property, const Json& value,
                        const std::string& where) const;
    void requestRender();
    void renderLoop();
    void renderOnce();
    std::string autoIdentifier(const std::string& type) const;
    void changed();
    Json stateLocked();

    const ProcessorFactory& factory_;
    std::filesystem::path file_;
    std::unique_ptr<Network> network_;
    std::string savedText_;
    std::vector<std::string> undo_, redo_;
    std::string lastMergeKey_;

    std::string previewPort_;  // "processor.outport" of an Image, or empty
    std::map<std::string, double> lastMilliseconds_;
    std::map<std::string, std::string> errors_;
    std::string renderError_;

    std::mutex mutex_;
    // state() answers from this snapshot, refreshed on every change, under its own lock.
    std::mutex stateMutex_;
    Json cachedState_;
    std::condition_variable renderWanted_;
    std::condition_variable rendered_;
    bool renderPending_ = false;
    bool stopping_ = false;
    std::uint64_t renderNumber_ = 0;
    std::uint64_t changeNumber_ = 0;
    std::string previewPng_;
    std::thread renderThread_;
};

}  // namespace strata::editor
