# The access points heard in one WiFi scan, strongest first (Vantage, issue 18). ROS has no
# standard message for it; a driver that wraps iw or NetworkManager publishes this.
Header header
string[] bssid
float32[] rssi_dbm
