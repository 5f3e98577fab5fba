# Colour-histogram observation and object encoders: classical descriptors that need no weights.
qnav_add_plugin(NAME histogram_encoders SOURCES histogram_encoders.cpp)
