#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <typeindex>
#include <vector>

namespace strata {

class Processor;
class InportBase;

// Data types carried by ports name themselves for messages and `strata info`:
//   struct Mesh { static constexpr std::string_view kDataTypeName = "Mesh"; ... };
template <typename T>
std::string dataTypeName() {
    return std::string(T::kDataTypeName);
}

class Port {
public:
    Port(std::string identifier, std::string help);
    virtual ~Port() = default;
    Port(const Port&) = delete;
    Port& operator=(const Port&) = delete;

    const std::string& identifier() const { return identifier_; }
    const std::string& help() const { return help_; }
    Processor* owner() const { return owner_; }
    void setOwner(Processor* owner) { owner_ = owner; }
    // "processor.port", for messages and workspaces.
    std::string path() const;

    virtual std::type_index dataType() const = 0;
    virtual std::string dataTypeName() const = 0;

private:
    std::string identifier_;
    std::string help_;
    Processor* owner_ = nullptr;
};

class OutportBase : public Port {
public:
    using Port::Port;

    const std::vector<InportBase*>& connections() const { return connections_; }
    virtual bool hasData() const = 0;
    virtual void clearData() = 0;

    // Whether anything reads this port's data: a connection, or a reader outside the network
    // (a viewer, a benchmark, a test reading the outport directly) that said so. A processor
    // may skip making a CPU copy of an output nobody reads (HybridCompositor's images stay on
    // the GPU then). Changing it invalidates nothing; the next run honours it.
    bool isRead() const { return !connections_.empty() || readOutside_; }
    void setReadOutside(bool read) { readOutside_ = read; }

protected:
    // Invalidates every processor that reads this port.
    void notifyNewData();

private:
    friend class Network;
    std::vector<InportBase*> connections_;
    bool readOutside_ = false;
};

class InportBase : public Port {
public:
    InportBase(std::string identifier, std::string help, bool optional, bool multi);

    bool isOptional() const { return optional_; }
    bool isMulti() const { return multi_; }
    bool isConnected() const { return !connections_.empty(); }
    const std::vector<OutportBase*>& connections() const { return connections_; }
    bool canConnectTo(const OutportBase& outport) const { return outport.dataType() == dataType(); }

private:
    friend class Network;
    bool optional_;
    bool multi_;
    std::vector<OutportBase*> connections_;
};

template <typename T>
class Outport : public OutportBase {
public:
    explicit Outport(std::string identifier, std::string help = "")
        : OutportBase(std::move(identifier), std::move(help)) {}

    std::type_index dataType() const override { return typeid(T); }
    std::string dataTypeName() const override { return strata::dataTypeName<T>(); }

    void setData(std::shared_ptr<const T> data) {
        data_ = std::move(data);
        notifyNewData();
    }
    const std::shared_ptr<const T>& getData() const { return data_; }
    bool hasData() const override { return data_ != nullptr; }
    void clearData() override { data_.reset(); }

private:
    std::shared_ptr<const T> data_;
};

// Reads the data of at most one outport.
template <typename T>
class Inport : public InportBase {
public:
    explicit Inport(std::string identifier, std::string help = "", bool optional = false)
        : InportBase(std::move(identifier), std::move(help), optional, false) {}

    std::type_index dataType() const override { return typeid(T); }
    std::string dataTypeName() const override { return strata::dataTypeName<T>(); }

    // The connected outport's data, or nullptr when unconnected.
    std::shared_ptr<const T> getData() const {
        if (connections().empty())
            return nullptr;
        return static_cast<const Outport<T>*>(connections().front())->getData();
    }
    bool hasData() const { return getData() != nullptr; }
};

// Reads the data of any number of outports, in connection order.
template <typename T>
class MultiInport : public InportBase {
public:
    explicit MultiInport(std::string identifier, std::string help = "", bool optional = true)
        : InportBase(std::move(identifier), std::move(help), optional, true) {}

    std::type_index dataType() const override { return typeid(T); }
    std::string dataTypeName() const override { return strata::dataTypeName<T>(); }

    std::vector<std::shared_ptr<const T>> getData() const {
        std::vector<std::shared_ptr<const T>> all;
        for (const OutportBase* outport : connections()) {
            if (auto data = static_cast<const Outport<T>*>(outport)->getData()) {
                all.push_back(std::move(data));
            }
        }
        return all;
    }
};

}  // namespace strata
