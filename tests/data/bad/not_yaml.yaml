model: unified
xi: [unclosed
