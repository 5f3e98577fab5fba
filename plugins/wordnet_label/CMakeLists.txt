# WordNet 3.0 label embeddings; the database files come from Debian's wordnet-base.
qnav_add_plugin(NAME wordnet_label SOURCES wordnet_label.cpp wordnet.cpp)
