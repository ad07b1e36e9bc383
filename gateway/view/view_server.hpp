// The web view's server (gateway/README.md, Live web view): HTTP and WebSocket on 127.0.0.1 with
// Boost.Beast, on a thread of its own at normal priority. GET / (and /view.js, /view.css) serves
// the page built into the binary (view_assets.hpp); the WebSocket at /ws sends the header, then
// every state so far (thinned on a long run: thin_history) as one "history" message, then each
// new state as it is published. The view is read-only: what a client sends is read and dropped.
// A client more than 256 messages behind is closed rather than waited for.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace flotilla::gateway {

class ViewServer {
 public:
  // Listens on 127.0.0.1:port; nullptr with the reason (naming the port) if it cannot.
  static std::unique_ptr<ViewServer> start(std::uint16_t port, std::string header_json, std::string& error);
  ~ViewServer();  // closes every connection and joins the thread
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  // From any thread: kept in the history and sent to every WebSocket client.
  void publish(std::string state_json);

  std::uint16_t port() const;
  std::uint64_t clients_seen() const;  // since the start
  std::uint64_t pages_served() const;  // HTTP responses

  struct Impl;

 private:
  explicit ViewServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace flotilla::gateway
