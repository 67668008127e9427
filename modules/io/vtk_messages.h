#pragma once

#include <string>
#include <vector>

class vtkDataReader;

namespace strata {

// VTK reports trouble by printing to its global output window (and to stderr through vtkLogger)
// and carrying on, often with partial data: a truncated legacy file only yields a "generic
// warning" and an array full of uninitialised values. Strata turns such problems into
// exceptions, so while a VtkMessageCapture lives, every VTK message raised on this thread is
// collected here instead of being printed. Captures nest; the innermost one receives the
// messages. Messages raised outside any capture go to Strata's Log (source "vtk"), never to
// stderr directly.
class VtkMessageCapture {
public:
    VtkMessageCapture();
    ~VtkMessageCapture();
    VtkMessageCapture(const VtkMessageCapture&) = delete;
    VtkMessageCapture& operator=(const VtkMessageCapture&) = delete;

    // Message texts without VTK's "ERROR: In file, line N" banner and object address.
    const std::vector<std::string>& errors() const { return errors_; }
    const std::vector<std::string>& warnings() const { return warnings_; }
    bool empty() const { return errors_.empty() && warnings_.empty(); }
    bool contains(const std::string& fragment) const;
    // vtkDataReader's way of saying that a legacy file ends early.
    bool reportsTruncatedFile() const;
    void clear();

    // The messages as one line for an error message: errors first, duplicates and pipeline
    // bookkeeping ("Algorithm ... returned failure for request") left out unless nothing else
    // was said.
    std::string summary() const;

    // Routes VTK's messages through Strata (idempotent, thread-safe). The constructor calls it.
    static void install();

private:
    friend class StrataVtkOutputWindow;
    std::vector<std::string> errors_;
    std::vector<std::string> warnings_;
};

// Reads a legacy VTK file with every array of each attribute type (by default vtkDataReader
// keeps only the first); problems arrive in the current VtkMessageCapture.
void readLegacyFile(vtkDataReader& reader);

}  // namespace strata
