#pragma once
// Where the socket and the data directory live when the configuration leaves them empty. The
// daemon and robotctl resolve the socket the same way, so both agree without configuration.
#include <filesystem>

namespace robotd {

// $RUNTIME_DIRECTORY/robotd.sock (systemd RuntimeDirectory=), else $XDG_RUNTIME_DIR/robotd/robotd.sock,
// else /run/robotd/robotd.sock for root, else /tmp/robotd-$UID/robotd.sock.
std::filesystem::path DefaultSocketPath();
// $STATE_DIRECTORY (systemd StateDirectory=), else $XDG_STATE_HOME/robotd, else /var/lib/robotd for
// root, else ~/.local/state/robotd.
std::filesystem::path DefaultDataDir();

}  // namespace robotd
