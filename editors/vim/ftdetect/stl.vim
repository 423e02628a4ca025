au BufRead,BufNewFile *.stl set filetype=stl
