" ftdetect/eventgraph.vim: `*.egraph` files are EventGraph.
autocmd BufNewFile,BufRead *.egraph setfiletype eventgraph
