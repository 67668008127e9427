#include "pdb_reader.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <tuple>

#include "core/error.h"
#include "core/logging.h"
#include "reader_support.h"
#include "text_scanner.h"

namespace strata {
namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
        s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
        s.remove_suffix(1);
    return s;
}

bool isAlphaText(std::string_view s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
        return std::isalpha(static_cast<unsigned char>(c)) != 0;
    });
}

std::optional<double> toDouble(std::string_view text) {
    text = trim(text);
    if (!text.empty() && text.front() == '+')
        text.remove_prefix(1);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size() ||
        !std::isfinite(value)) {
        return std::nullopt;
    }
    return value;
}

std::optional<int> toInt(std::string_view text) {
    text = trim(text);
    if (!text.empty() && text.front() == '+')
        text.remove_prefix(1);
    int value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size())
        return std::nullopt;
    return value;
}

class Parser {
public:
    Parser(std::string name, MoleculeFormat format, const MoleculeReadOptions& options,
           std::string who)
        : name_(std::move(name)), format_(format), options_(options), who_(std::move(who)) {
        result_.molecule = std::make_shared<Molecule>();
        result_.molecule->name = name_;
        result_.molecule->hasCharges = format == MoleculeFormat::Pqr;
        result_.models = 0;
    }

    void parse(std::string_view text) {
        std::size_t begin = 0;
        while (begin < text.size()) {
            std::size_t end = text.find('\n', begin);
            if (end == std::string_view::npos)
                end = text.size();
            std::string_view line = text.substr(begin, end - begin);
            if (!line.empty() && line.back() == '\r')
                line.remove_suffix(1);
            ++lineNumber_;
            parseLine(line);
            begin = end + 1;
        }
    }

    MoleculeReadResult finish() {
        Molecule& m = *result_.molecule;
        if (m.atoms.empty()) {
            if (result_.watersDropped > 0) {
                throw fileError("no atoms left after dropping " +
                                std::to_string(result_.watersDropped) + " water atoms");
            }
            throw fileError("no atoms (no ATOM or HETATM records)");
        }
        result_.models = std::max(result_.models, 1);
        if (result_.models > 1) {
            Log::warn(who_, "'" + name_ + "': " + std::to_string(result_.models) +
                                " models; reading only the first");
        }
        if (result_.alternatesDropped > 0) {
            Log::info(who_, "'" + name_ + "': " + std::to_string(alternateAtoms_.size()) +
                                " atoms have alternate locations; kept one each (blank or 'A', "
                                "else the first), dropped " +
                                std::to_string(result_.alternatesDropped) + " records");
        }
        return std::move(result_);
    }

private:
    Error fileError(const std::string& what) const {
        return Error(who_ + ": '" + name_ + "': " + what);
    }
    Error lineError(const std::string& what) const {
        return fileError("line " + std::to_string(lineNumber_) + ": " + what);
    }

    // Columns `first`..`last` (1-based, inclusive) of a fixed-column line; shorter lines give
    // what they have.
    static std::string_view columns(std::string_view line, std::size_t first, std::size_t last) {
        if (line.size() < first)
            return {};
        return line.substr(first - 1, std::min(line.size(), last) - (first - 1));
    }
    double number(std::string_view line, std::size_t first, std::size_t last,
                  const char* what) const {
        const std::string_view text = columns(line, first, last);
        const auto v = toDouble(text);
        if (!v) {
            throw lineError(std::string(what) + " (columns " + std::to_string(first) + "-" +
                            std::to_string(last) + ") is not a number: '" + std::string(text) +
                            "'");
        }
        return *v;
    }
    int integer(std::string_view line, std::size_t first, std::size_t last,
                const char* what) const {
        const std::string_view text = columns(line, first, last);
        const auto v = toInt(text);
        if (!v) {
            throw lineError(std::string(what) + " (columns " + std::to_string(first) + "-" +
                            std::to_string(last) + ") is not an integer: '" + std::string(text) +
                            "'");
        }
        return *v;
    }
    static char column(std::string_view line, std::size_t c) {
        return line.size() >= c ? line[c - 1] : ' ';
    }

    void parseLine(std::string_view line) {
        // PDB record names fill columns 1-6; PQR's are the first word.
        std::string_view record = trim(columns(line, 1, 6));
        if (format_ == MoleculeFormat::Pqr) {
            record = trim(line);
            record = record.substr(0, std::min(record.find_first_of(" \t"), record.size()));
        }
        if (record == "MODEL") {
            ++result_.models;
            if (result_.models > 1)
                inFirstModel_ = false;
            return;
        }
        if (record == "ENDMDL") {
            inFirstModel_ = false;
            return;
        }
        if (record == "ATOM" || record == "HETATM") {
            if (!inFirstModel_)
                return;
            Atom atom = format_ == MoleculeFormat::Pdb ? pdbAtom(line) : pqrAtom(line);
            atom.hetero = record == "HETATM";
            add(std::move(atom));
            return;
        }
        if (format_ == MoleculeFormat::Pdb && (record == "HELIX" || record == "SHEET")) {
            structure(line, record == "HELIX");
        }
    }

    Atom pdbAtom(std::string_view line) const {
        if (line.size() < 54) {
            throw lineError(std::string(trim(columns(line, 1, 6))) + " record is " +
                            std::to_string(line.size()) +
                            " characters long; x, y, z need columns 31-54: '" + std::string(line) +
                            "'");
        }
        Atom a;
        a.serial = toInt(columns(line, 7, 11)).value_or(0);
        const std::string_view nameField = columns(line, 13, 16);
        a.name = std::string(trim(nameField));
        if (a.name.empty())
            throw lineError("atom name (columns 13-16) is blank");
        a.alternateLocation = column(line, 17);
        a.residueName = std::string(trim(columns(line, 18, 20)));
        a.chain = column(line, 22);
        a.residueNumber = integer(line, 23, 26, "residue number");
        a.insertionCode = column(line, 27);
        a.position = {number(line, 31, 38, "x"), number(line, 39, 46, "y"),
                      number(line, 47, 54, "z")};
        if (!trim(columns(line, 55, 60)).empty())
            a.occupancy = number(line, 55, 60, "occupancy");
        if (!trim(columns(line, 61, 66)).empty())
            a.bFactor = number(line, 61, 66, "B-factor");
        const std::string_view element = trim(columns(line, 77, 78));
        if (element.empty()) {
            a.element = inferElement(nameField, a.residueName, true);
            if (a.element.empty()) {
                throw lineError("cannot infer the element from atom name '" + a.name +
                                "'; give it in columns 77-78");
            }
        } else if (isAlphaText(element)) {
            a.element = capitaliseElement(element);
        } else {
            throw lineError("element (columns 77-78) is not an element symbol: '" +
                            std::string(element) + "'");
        }
        return a;
    }

    Atom pqrAtom(std::string_view line) const {
        std::vector<std::string_view> fields;
        for (std::size_t i = 0; i < line.size();) {
            while (i < line.size() && (line[i] == ' ' || line[i] == '\t'))
                ++i;
            const std::size_t start = i;
            while (i < line.size() && line[i] != ' ' && line[i] != '\t')
                ++i;
            if (i > start)
                fields.push_back(line.substr(start, i - start));
        }
        if (fields.size() != 10 && fields.size() != 11) {
            throw lineError(
                "expected 'ATOM serial name resName [chain] resSeq x y z charge "
                "radius' (10 or 11 fields), got " +
                std::to_string(fields.size()) + ": '" + std::string(line) + "'");
        }
        const bool hasChain = fields.size() == 11;
        Atom a;
        a.serial = toInt(fields[1]).value_or(0);
        a.name = std::string(fields[2]);
        a.residueName = std::string(fields[3]);
        if (hasChain) {
            if (fields[4].size() != 1) {
                throw lineError("chain identifier must be one character, got '" +
                                std::string(fields[4]) + "'");
            }
            a.chain = fields[4][0];
        }
        const std::size_t n = hasChain ? 5 : 4;
        // The residue number may carry an insertion code: "52A".
        std::string_view residue = fields[n];
        if (residue.size() > 1 && std::isalpha(static_cast<unsigned char>(residue.back()))) {
            a.insertionCode = residue.back();
            residue.remove_suffix(1);
        }
        const auto field = [&](std::size_t k, const char* what) {
            const auto v = toDouble(fields[k]);
            if (!v) {
                throw lineError(std::string(what) + " (field " + std::to_string(k + 1) +
                                ") is not a number: '" + std::string(fields[k]) + "'");
            }
            return *v;
        };
        const auto number = toInt(residue);
        if (!number) {
            throw lineError("residue number (field " + std::to_string(n + 1) +
                            ") is not an integer: '" + std::string(fields[n]) + "'");
        }
        a.residueNumber = *number;
        a.position = {field(n + 1, "x"), field(n + 2, "y"), field(n + 3, "z")};
        a.charge = field(n + 4, "charge");
        a.radius = field(n + 5, "radius");
        if (a.radius < 0.0) {
            throw lineError("radius (field " + std::to_string(n + 6) + ") is negative: '" +
                            std::string(fields[n + 5]) + "'");
        }
        a.element = inferElement(a.name, a.residueName, false);
        if (a.element.empty()) {
            throw lineError("cannot infer the element from atom name '" + a.name + "'");
        }
        return a;
    }

    void add(Atom atom) {
        if (options_.dropWaters && atom.isWater()) {
            ++result_.watersDropped;
            return;
        }
        auto& atoms = result_.molecule->atoms;
        if (atom.alternateLocation == ' ') {
            atoms.push_back(std::move(atom));
            return;
        }
        // Alternate conformations of one atom share chain, residue and name (the residue name
        // may differ: microheterogeneity).
        const auto key =
            std::make_tuple(atom.chain, atom.residueNumber, atom.insertionCode, atom.name);
        const auto [it, inserted] = alternateAtoms_.try_emplace(key, atoms.size());
        if (inserted) {
            atoms.push_back(std::move(atom));
            return;
        }
        ++result_.alternatesDropped;
        Atom& kept = atoms[it->second];
        if (atom.alternateLocation == 'A' && kept.alternateLocation != 'A')
            kept = std::move(atom);
    }

    void structure(std::string_view line, bool helix) {
        const char* what = helix ? "HELIX" : "SHEET";
        if (line.size() < 37) {
            throw lineError(std::string(what) + " record is " + std::to_string(line.size()) +
                            " characters long; the residue range needs columns up to 37: '" +
                            std::string(line) + "'");
        }
        SecondaryStructure s;
        s.kind = helix ? SecondaryStructure::Kind::Helix : SecondaryStructure::Kind::Sheet;
        if (helix) {
            s.first = {column(line, 20), integer(line, 22, 25, "first residue number"),
                       column(line, 26)};
            s.last = {column(line, 32), integer(line, 34, 37, "last residue number"),
                      column(line, 38)};
        } else {
            s.first = {column(line, 22), integer(line, 23, 26, "first residue number"),
                       column(line, 27)};
            s.last = {column(line, 33), integer(line, 34, 37, "last residue number"),
                      column(line, 38)};
        }
        if (s.first.chain != s.last.chain) {
            throw lineError(std::string(what) + " record spans chains '" +
                            std::string(1, s.first.chain) + "' and '" +
                            std::string(1, s.last.chain) + "'");
        }
        result_.molecule->structures.push_back(s);
    }

    std::string name_;
    MoleculeFormat format_;
    MoleculeReadOptions options_;
    std::string who_;
    MoleculeReadResult result_;
    int lineNumber_ = 0;
    bool inFirstModel_ = true;
    std::map<std::tuple<char, int, char, std::string>, std::size_t> alternateAtoms_;
};

}  // namespace

std::vector<std::string> moleculeExtensions() {
    return {".pdb", ".ent", ".pqr"};
}

MoleculeReadResult parseMolecule(std::string_view text, MoleculeFormat format,
                                 const std::string& name, const MoleculeReadOptions& options,
                                 const std::string& who) {
    Parser parser(name, format, options, who);
    parser.parse(text);
    return parser.finish();
}

MoleculeReadResult readMolecule(const std::string& path, const MoleculeReadOptions& options,
                                const std::string& who) {
    checkReadableFile(path, moleculeExtensions(), who);
    return guardAllocations(path, who, [&] {
        // A regular file no larger than the allocation limit; the atoms it makes are
        // proportional to its length.
        std::string text;
        try {
            text = TextScanner::readFile(path);
        } catch (const Error& e) {
            throw Error(who + ": '" + path + "': " + e.what());
        }
        const MoleculeFormat format =
            lowerExtension(path) == ".pqr" ? MoleculeFormat::Pqr : MoleculeFormat::Pdb;
        return parseMolecule(text, format, path, options, who);
    });
}

}  // namespace strata
