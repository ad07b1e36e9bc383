#include "gateway/view/view_server.hpp"

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>
#include <pthread.h>

#include <atomic>
#include <deque>
#include <set>
#include <thread>
#include <vector>

#include "gateway/view/view_assets.hpp"
#include "gateway/view/view_state.hpp"

namespace flotilla::gateway {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Message = std::shared_ptr<const std::string>;
constexpr std::size_t kMaxQueued = 256;
constexpr std::size_t kMaxHistory = 9000;  // states a new client gets at most: 30 min at 5 a second

class WsSession;

}  // namespace

struct ViewServer::Impl {
  asio::io_context io{1};
  tcp::acceptor acceptor{io};
  std::thread thread;
  Message header;
  std::vector<Message> history;  // the io thread's
  std::set<std::shared_ptr<WsSession>> sessions;
  std::atomic<std::uint64_t> clients_seen{0}, pages{0};
  std::uint16_t port = 0;
  void accept();
  void join(const std::shared_ptr<WsSession>& s);
  void leave(const std::shared_ptr<WsSession>& s) { sessions.erase(s); }
};

namespace {

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(beast::tcp_stream stream, ViewServer::Impl& server) : ws_(std::move(stream)), server_(server) {}
  void run(http::request<http::string_body> request) {
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->server_.join(self);
    });
  }
  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t n) {
      if (ec) return self->server_.leave(self);
      self->in_.consume(n);  // read-only: dropped
      self->read();
    });
  }
  void send(Message m) {
    if (queue_.size() >= kMaxQueued) {
      server_.leave(shared_from_this());
      beast::error_code ignored;
      beast::get_lowest_layer(ws_).socket().close(ignored);
      return;
    }
    queue_.push_back(std::move(m));
    if (queue_.size() == 1) write();
  }

 private:
  void write() {
    ws_.text(true);
    ws_.async_write(asio::buffer(*queue_.front()), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->server_.leave(self);
      self->queue_.pop_front();
      if (!self->queue_.empty()) self->write();
    });
  }
  websocket::stream<beast::tcp_stream> ws_;
  ViewServer::Impl& server_;
  beast::flat_buffer in_;
  std::deque<Message> queue_;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, ViewServer::Impl& server) : stream_(std::move(socket)), server_(server) {}
  void run() {
    http::async_read(stream_, buffer_, request_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (!ec) self->respond();
    });
  }

 private:
  void respond() {
    if (websocket::is_upgrade(request_) && request_.target() == "/ws") {
      std::make_shared<WsSession>(std::move(stream_), server_)->run(std::move(request_));
      return;
    }
    std::string target(request_.target());
    target = target.substr(0, target.find('?'));
    const ViewAsset* asset = view_asset(target == "/" ? "/index.html" : target);
    auto response = std::make_shared<http::response<http::string_body>>(
        asset != nullptr ? http::status::ok : http::status::not_found, request_.version());
    response->set(http::field::content_type, asset != nullptr ? asset->content_type : "text/plain");
    response->set(http::field::cache_control, "no-store");
    response->body() = asset != nullptr ? std::string(asset->body) : "not found\n";
    response->keep_alive(false);
    response->prepare_payload();
    ++server_.pages;
    http::async_write(stream_, *response, [self = shared_from_this(), response](beast::error_code, std::size_t) {
      beast::error_code ignored;
      self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    });
  }
  beast::tcp_stream stream_;
  ViewServer::Impl& server_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
};

}  // namespace

void ViewServer::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec) return;  // closed: the server stops
    std::make_shared<HttpSession>(std::move(socket), *this)->run();
    accept();
  });
}

void ViewServer::Impl::join(const std::shared_ptr<WsSession>& s) {
  sessions.insert(s);
  clients_seen.fetch_add(1);
  s->send(header);
  nlohmann::ordered_json states = nlohmann::ordered_json::array();
  for (const Message& m : history) states.push_back(nlohmann::ordered_json::parse(*m));
  s->send(std::make_shared<const std::string>(nlohmann::ordered_json{{"type", "history"}, {"states", states}}.dump()));
  s->read();
}

ViewServer::ViewServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

std::unique_ptr<ViewServer> ViewServer::start(std::uint16_t port, std::string header_json, std::string& error) {
  auto impl = std::make_unique<Impl>();
  impl->header = std::make_shared<const std::string>(std::move(header_json));
  beast::error_code ec;
  const tcp::endpoint at(asio::ip::make_address("127.0.0.1"), port);
  impl->acceptor.open(at.protocol(), ec);
  if (!ec) impl->acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) impl->acceptor.bind(at, ec);
  if (!ec) impl->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    error = "web view: cannot listen on 127.0.0.1:" + std::to_string(port) + " (shore.view_port): " + ec.message();
    return nullptr;
  }
  impl->port = impl->acceptor.local_endpoint().port();
  impl->accept();
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] { raw->io.run(); });
  pthread_setname_np(impl->thread.native_handle(), "web-view");
  return std::unique_ptr<ViewServer>(new ViewServer(std::move(impl)));
}

ViewServer::~ViewServer() {
  impl_->io.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void ViewServer::publish(std::string state_json) {
  auto m = std::make_shared<const std::string>(std::move(state_json));
  asio::post(impl_->io, [impl = impl_.get(), m] {
    impl->history.push_back(m);
    thin_history(impl->history, kMaxHistory);
    const auto sessions = impl->sessions;  // send() may close and remove one
    for (const auto& s : sessions) s->send(m);
  });
}

std::uint16_t ViewServer::port() const { return impl_->port; }
std::uint64_t ViewServer::clients_seen() const { return impl_->clients_seen.load(); }
std::uint64_t ViewServer::pages_served() const { return impl_->pages.load(); }

}  // namespace flotilla::gateway
